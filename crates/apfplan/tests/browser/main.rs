//! `view.html` in a real browser: Debian's headless Chromium opens the page from disk (no
//! server, no network) for every shipped scenario, a flown track, a 2000 x 2000 terrain, a
//! moving world (`moving.rs`) and shipped swarms (`swarm.rs`), and the test reads the scene back
//! through the page's `window.apfplan` inspection object.
//!
//! Chromium is driven over its DevTools pipe by the small client in `cdp.rs` (JSON through
//! `serde_json`, no WebSocket, no port, nothing downloaded). Without `/usr/bin/chromium` (or
//! the browser `APFPLAN_CHROMIUM` names) each
//! test says so loudly and passes, unless `CI` is set or `APFPLAN_REQUIRE_BROWSER=1`, when it
//! fails. `.ci/run` installs Chromium where it is missing.
//!
//! With `APFPLAN_BLESS=1` the test also rewrites the screenshots of the shipped scenarios, the
//! track, the flights and every shipped swarm in `docs/pictures/` (`view-<scenario>.png`).

mod cdp;
mod moving;
mod swarm;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::Duration;

use serde_json::{Value, json};

use cdp::Browser;

/// One browser at a time: the open-time bound is measured on an otherwise idle test binary.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 800;

/// The workspace root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

/// Runs `apfplan ARGS` in `dir`; panics unless it exits 0.
fn apfplan(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_apfplan"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "apfplan {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs `apfplan COMMAND SCENARIO --view --out OUT --quiet` in `dir`; panics unless it exits 0.
fn run_with_view(dir: &Path, command: &str, scenario: &Path, out: &Path) {
    apfplan(
        dir,
        &[
            command,
            scenario.to_str().expect("utf-8"),
            "--view",
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
}

/// The browser, or `None` (after saying so loudly) when it is missing and not required.
///
/// # Panics
/// When it is missing and `CI` is set or `APFPLAN_REQUIRE_BROWSER=1`.
fn browser() -> Option<Browser> {
    if let Some(b) = Browser::launch() {
        return Some(b);
    }
    let required = std::env::var_os("CI").is_some()
        || std::env::var("APFPLAN_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    let message = format!(
        "\n!!!!!!!!\n!!!!!!!! NO BROWSER: {} is missing, so view.html is NOT tested in a browser.\n\
         !!!!!!!! Install it with `apt-get install -y chromium` (.ci/run does).\n!!!!!!!!\n",
        cdp::chromium()
    );
    assert!(
        !required,
        "{message}(required: CI or APFPLAN_REQUIRE_BROWSER=1)"
    );
    // Straight to the process's stderr, past the test harness's capture, so that it shows.
    let _ = std::io::Write::write_all(&mut std::io::stderr(), message.as_bytes());
    None
}

/// What a browser test starts with: its turn (one browser at a time), the browser and a
/// scratch folder.
struct Bench {
    _turn: std::sync::MutexGuard<'static, ()>,
    b: Browser,
    dir: tempfile::TempDir,
}

/// The bench, or `None` when the browser is missing and not required ([`browser`]).
fn bench() -> Option<Bench> {
    let turn = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    Some(Bench {
        _turn: turn,
        b: browser()?,
        dir: tempfile::tempdir().expect("tempdir"),
    })
}

/// An opened page and what was measured while opening it.
struct Opened {
    session: String,
    open_ms: f64,
}

/// Opens `file` in a new page and waits for the viewer to be ready (its first frame drawn).
fn open(b: &mut Browser, file: &Path) -> Opened {
    let session = b.page(WIDTH, HEIGHT);
    let url = format!("file://{}", file.display());
    b.navigate(&session, &url);
    b.wait_for(
        &session,
        "window.apfplan !== undefined && window.apfplan.ready === true",
        Duration::from_secs(60),
    );
    let open_ms = b
        .eval(&session, "window.apfplan.openMs")
        .as_f64()
        .expect("ms");
    Opened { session, open_ms }
}

/// Asserts that the page logged no error and no request failed.
fn assert_clean(b: &mut Browser, s: &str) {
    let errors = b.errors(s);
    assert!(errors.is_empty(), "the page reported errors: {errors:#?}");
}

/// Pixel statistics of a screenshot's middle (clear of the panels at the edges): several
/// distinct colours, and more than `min_share` of the pixels not the background.
fn assert_not_blank(png_bytes: &[u8], what: &str, min_share: f64) {
    let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let channels = info.color_type.samples();
    let (w, h) = (info.width as usize, info.height as usize);
    assert_eq!((w, h), (WIDTH as usize, HEIGHT as usize), "{what}");
    let background = [0xf4, 0xf6, 0xf8];
    let mut colours = std::collections::BTreeSet::new();
    let (mut total, mut drawn) = (0usize, 0usize);
    for y in h / 4..h * 3 / 4 {
        for x in w / 3..w * 2 / 3 {
            let i = (y * w + x) * channels;
            let px = [buf[i], buf[i + 1], buf[i + 2]];
            colours.insert(px.map(|c| c >> 3));
            total += 1;
            drawn += usize::from(px.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 6));
        }
    }
    let share = drawn as f64 / total as f64;
    assert!(
        colours.len() >= 24 && share > min_share,
        "{what}: the screenshot looks blank: {} colours, {:.1} % drawn",
        colours.len(),
        100.0 * share
    );
}

/// The meshes expected per obstacle: one, or one per part of a compound.
fn expected_meshes(scenario: &Path) -> Value {
    let sc = apfplan::scenario::load(scenario).expect("a shipped scenario");
    let mut map = serde_json::Map::new();
    for o in &sc.obstacles {
        let n = match &o.shape {
            apfplan::scenario::Shape::Compound { parts } => parts.len(),
            _ => 1,
        };
        map.insert(o.name.clone(), json!(n));
    }
    Value::Object(map)
}

/// Where the rows `(t, x, y, z)` put the UAV at `t`, linearly between rows.
fn interpolate(rows: &[[f64; 4]], t: f64) -> [f64; 3] {
    let i = rows.partition_point(|r| r[0] <= t).clamp(1, rows.len() - 1);
    let (a, b) = (rows[i - 1], rows[i]);
    let s = ((t - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
    [1, 2, 3].map(|k| a[k] + s * (b[k] - a[k]))
}

/// Saves the page's screenshot as the shipped scenario's picture when blessing.
fn keep_picture(png_bytes: &[u8], scenario: &str) {
    if std::env::var_os("APFPLAN_BLESS").is_some() {
        let path = root().join(format!("docs/pictures/view-{scenario}.png"));
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("docs/pictures");
        std::fs::write(&path, png_bytes).expect("write the picture");
    }
}

/// The pointer over the improved plan's middle sample (seen from above) shows that sample's
/// time, position and values.
fn hover_shows_the_sample(b: &mut Browser, s: &str, name: &str) {
    let n = b
        .eval(
            s,
            "window.apfplan.data.plans.find((p) => p.method === 'improved').t.length",
        )
        .as_u64()
        .expect("a length");
    let i = n / 2;
    let [x, y]: [f64; 2] =
        serde_json::from_value(b.eval(s, &format!("window.apfplan.screenOf('improved', {i})")))
            .expect("a point");
    b.call(
        Some(s),
        "Input.dispatchMouseEvent",
        json!({"type": "mouseMoved", "x": x, "y": y}),
    );
    b.wait_for(
        s,
        "document.getElementById('hover').style.display === 'block'",
        Duration::from_secs(10),
    );
    let text = b.eval(s, "document.getElementById('hover').textContent");
    let text = text.as_str().expect("text");
    // The sample it names (by its time) is drawn under the pointer: where a path lingers,
    // several are, and the nearest to the eye is shown.
    let t = text
        .lines()
        .nth(1)
        .and_then(|l| l.strip_prefix("t "))
        .and_then(|l| l.strip_suffix(" s"))
        .unwrap_or_else(|| panic!("{name}: hover shows {text:?}"));
    let at: [f64; 2] = serde_json::from_value(b.eval(
        s,
        &format!(
            "(() => {{ const p = window.apfplan.data.plans.find((p) => p.method === 'improved'); \
             return window.apfplan.screenOf('improved', p.t.findIndex((t) => t.toFixed(2) === '{t}')); }})()"
        ),
    ))
    .expect("a point");
    let off = (at[0] - x).hypot(at[1] - y);
    assert!(
        text.starts_with("improved")
            && off < 12.0
            && text.contains("|u|")
            && text.contains("clearance"),
        "{name}: hover shows {text:?}, drawn {off:.1} px from the pointer"
    );
    b.call(
        Some(s),
        "Input.dispatchMouseEvent",
        json!({"type": "mouseMoved", "x": 5, "y": 5}),
    );
}

/// A plan scene: `apfplan plan SCENARIO --view`, opened; the scene graph, the colour modes,
/// the cameras and a screenshot.
fn plan_scene(name: &str, expect_terrain: bool) {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let scenario = root().join(format!("scenarios/{name}.toml"));
    let out = dir.path().join(name);
    run_with_view(dir.path(), "plan", &scenario, &out);
    let page = open(&mut b, &out.join("view.html"));
    let s = page.session.as_str();
    let counts = b.eval(s, "window.apfplan.counts()");
    assert_eq!(
        counts["obstacles"],
        expected_meshes(&scenario),
        "{name}: {counts}"
    );
    assert_eq!(
        counts["plans"],
        json!({"traditional": 1, "improved": 1}),
        "{name}"
    );
    assert_eq!(counts["uavs"], json!({}), "{name}");
    assert_eq!(
        counts["terrain"],
        json!(usize::from(expect_terrain)),
        "{name}"
    );
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let stuck: serde_json::Map<String, Value> = summary["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .filter(|r| r["status"] != "arrived")
        .map(|r| (r["method"].as_str().expect("a method").to_owned(), json!(1)))
        .collect();
    assert_eq!(counts["stuck"], Value::Object(stuck), "{name}");
    // Every colour mode and camera draws without an error.
    for mode in ["speed", "control", "method"] {
        b.eval(s, &format!("window.apfplan.setColour('{mode}')"));
    }
    for cam in ["side", "free", "top"] {
        b.eval(s, &format!("window.apfplan.view('{cam}')"));
    }
    hover_shows_the_sample(&mut b, s, name);
    if expect_terrain {
        // Heights stretched three times: a point of the plan above the ground moves on screen.
        let before = b.eval(s, "window.apfplan.screenOf('improved', 1)");
        b.eval(s, "(() => { const e = document.getElementById('exaggeration'); e.value = '3'; e.dispatchEvent(new Event('input')); })()");
        let after = b.eval(s, "window.apfplan.screenOf('improved', 1)");
        assert_ne!(
            before, after,
            "{name}: the height exaggeration moved nothing"
        );
        b.eval(s, "(() => { const e = document.getElementById('exaggeration'); e.value = '1'; e.dispatchEvent(new Event('input')); })()");
        assert_eq!(
            b.eval(s, "window.apfplan.screenOf('improved', 1)"),
            before,
            "{name}"
        );
    }
    b.eval(s, "window.apfplan.view('free')");
    let [t0, t1]: [f64; 2] =
        serde_json::from_value(b.eval(s, "window.apfplan.timeRange")).expect("a range");
    b.eval(
        s,
        &format!("window.apfplan.setTime({})", t0 + 0.6 * (t1 - t0)),
    );
    std::thread::sleep(Duration::from_millis(200));
    let shot = b.screenshot(s);
    assert_not_blank(&shot, name, 0.15);
    keep_picture(&shot, name);
    assert_clean(&mut b, s);
}

#[test]
fn a_static_scene_shows_every_obstacle_and_plan() {
    plan_scene("paper-example1-b", false);
}

#[test]
fn a_terrain_scene_shows_the_terrain_and_both_plans() {
    plan_scene("paper-example2", true);
}

#[test]
fn the_other_shipped_scenarios_open_cleanly() {
    plan_scene("paper-example1-a", false);
    plan_scene("paper-example2-escape", true);
}

#[test]
fn the_time_slider_puts_the_flown_quadrotor_where_track_csv_has_it() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let out = dir.path().join("track");
    apfplan(
        dir.path(),
        &[
            "track",
            "--view",
            "--out",
            out.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    let csv = std::fs::read_to_string(out.join("track.csv")).expect("track.csv");
    let rows: Vec<[f64; 4]> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            [f[0], f[4], f[5], f[6]]
        })
        .collect();
    let page = open(&mut b, &out.join("view.html"));
    let s = page.session.as_str();
    let counts = b.eval(s, "window.apfplan.counts()");
    assert_eq!(counts["uavs"], json!({"quadrotor": 1}), "{counts}");
    assert_eq!(counts["paths"], json!({"quadrotor": 1}), "{counts}");
    assert_eq!(counts["plans"], json!({"improved": 1}), "{counts}");
    let (first, last) = (rows[0][0], rows[rows.len() - 1][0]);
    // Row times, times between rows, the ends.
    let mut times = vec![first, last, rows[rows.len() / 2][0]];
    for k in 1..=25 {
        let f = f64::from(k) / 26.0;
        times.push(first + f * (last - first) + 0.0137);
    }
    let mut worst = 0.0f64;
    for t in times {
        let t = t.min(last);
        b.eval(s, &format!("window.apfplan.setTime({t:?})"));
        let shown: [f64; 3] =
            serde_json::from_value(b.eval(s, "window.apfplan.uavPosition('quadrotor')"))
                .expect("a position");
        let expected = interpolate(&rows, t);
        let d = (0..3)
            .map(|k| (shown[k] - expected[k]).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d);
        assert!(
            d < 1e-6,
            "t = {t}: the page shows {shown:?}, track.csv {expected:?}"
        );
    }
    eprintln!("largest slider error {worst:e} m");
    // The readout says the time and the quadrotor's position at it.
    let t = rows[rows.len() / 2][0];
    b.eval(s, &format!("window.apfplan.setTime({t:?})"));
    let readout = b.eval(s, "document.getElementById('readout').textContent");
    let p = interpolate(&rows, t);
    let line = format!("quadrotor ({:.2}, {:.2}, {:.2})", p[0], p[1], p[2]);
    let readout = readout.as_str().expect("text");
    assert!(
        readout.starts_with(&format!("t {t:.2} s")) && readout.contains(&line),
        "{readout:?} lacks {line:?}"
    );
    // The slider element moves the marker the same way.
    let t = rows[rows.len() / 3][0] + 0.05;
    let moved: [f64; 3] = serde_json::from_value(b.eval(
        s,
        &format!(
            "(() => {{ const e = document.getElementById('time'); e.value = '{t}'; \
             e.dispatchEvent(new Event('input')); return window.apfplan.uavPosition('quadrotor'); }})()"
        ),
    ))
    .expect("a position");
    let expected = interpolate(&rows, t);
    assert!(
        (0..3).all(|k| (moved[k] - expected[k]).abs() < 1e-6),
        "{moved:?} {expected:?}"
    );
    // Playing runs the clock forward.
    b.eval(s, "window.apfplan.setPlaying(true)");
    b.wait_for(
        s,
        &format!("window.apfplan.time() > {t:?}"),
        Duration::from_secs(10),
    );
    b.eval(s, "window.apfplan.setPlaying(false)");
    let shot = b.screenshot(s);
    assert_not_blank(&shot, "track", 0.15);
    keep_picture(&shot, "track-paper-example1-b");
    assert_clean(&mut b, s);
}

/// A 2000 x 2000 terrain and a 3000-step plan: the page opens (first frame drawn) in under 2 s,
/// the terrain decimated to 256 x 256 for display and the legend saying so. The best of three
/// openings counts, so that a passing load on the machine does not decide.
#[test]
fn a_3000_step_plan_over_a_2000_by_2000_terrain_opens_in_under_2_s() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let scenario = dir.path().join("big.toml");
    std::fs::write(
        &scenario,
        r#"name = "big-terrain"
[space]
min = [0.0, 0.0, 0.0]
max = [1999.0, 1999.0, 800.0]
[mission]
start = [100.0, 100.0, 400.0]
target = [1900.0, 1900.0, 400.0]
[ground]
kind = "peaks"
base = 0.0
resolution = 1.0
peaks = [
  { center = [600.0, 1400.0], height = 300.0, sigma = [250.0, 200.0] },
  { center = [1300.0, 700.0], height = 250.0, sigma = [300.0, 300.0] },
  { center = [1000.0, 1000.0], height = 150.0, sigma = [120.0, 400.0] },
]
"#,
    )
    .expect("write the scenario");
    // A 3000-step plan (3001 samples) winding from the start to the target at 400 m.
    let out = dir.path().join("big");
    std::fs::create_dir(&out).expect("the run's folder");
    let mut csv = String::from("k,t,x,y,z,vx,vy,vz,ax,ay,az,ux,uy,uz\n");
    for k in 0..=3000u32 {
        let f = f64::from(k) / 3000.0;
        let w = (f * 12.0 * std::f64::consts::PI).sin() * 150.0;
        let (x, y) = (100.0 + 1800.0 * f + w, 100.0 + 1800.0 * f - w);
        let _ = writeln!(csv, "{k},{k},{x},{y},400,0.6,0.6,0,0,0,0,0.01,0,0");
    }
    std::fs::write(out.join("improved.csv"), csv).expect("write the plan");
    std::fs::write(
        out.join("summary.json"),
        r#"{"scenario": "big-terrain", "runs": [{"method": "improved", "status": "arrived", "reason": "made for the test"}]}"#,
    )
    .expect("write the summary");
    apfplan(
        dir.path(),
        &[
            "view",
            out.to_str().expect("utf-8"),
            "--scenario",
            scenario.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    let page = out.join("view.html");
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let opened = open(&mut b, &page);
        let s = opened.session.as_str();
        assert_clean(&mut b, s);
        let shown = b.eval(s, "[window.apfplan.data.ground.xs.length, window.apfplan.data.ground.ys.length, window.apfplan.data.plans[0].t.length]");
        assert_eq!(shown, json!([256, 256, 3001]));
        let legend = b.eval(s, "document.getElementById('legend').textContent");
        assert!(
            legend.as_str().is_some_and(
                |l| l.contains("decimated for display: 256 x 256 of its 2000 x 2000 samples")
            ),
            "{legend}"
        );
        best = best.min(opened.open_ms);
        b.call(Some(s), "Page.close", json!({}));
    }
    eprintln!("opened in {best:.0} ms (best of 3)");
    assert!(best < 2000.0, "the page took {best:.0} ms to open");
}
