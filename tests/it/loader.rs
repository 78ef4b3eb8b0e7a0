//! The scenario loader: every shipped scenario, every obstacle kind, the overrides, the
//! terrain grids and the error key paths.

use std::path::{Path, PathBuf};

use apf_field::{Field, Obstacle};
use apfplan::scenario::{self, ErrorKind, GroundShape, Scenario, ScenarioError, Shape, Source};
use nalgebra::Vector3;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn from_str(text: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
    scenario::from_source(Source {
        file: "inline.toml".into(),
        dir: dir.to_path_buf(),
        text: text.into(),
    })
}

const HEAD: &str = r#"
name = "t"
[space]
min = [0.0, 0.0, 0.0]
max = [600.0, 600.0, 100.0]
[mission]
start = [0.0, 300.0, 5.0]
target = [600.0, 600.0, 40.0]
"#;

fn err(text: &str) -> ScenarioError {
    from_str(&format!("{HEAD}{text}"), &root()).expect_err("must be rejected")
}

#[test]
fn every_shipped_scenario_loads_into_a_valid_problem() {
    let mut n = 0;
    for e in std::fs::read_dir(root().join("scenarios"))
        .expect("scenarios/")
        .flatten()
    {
        let path = e.path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        n += 1;
        let sc = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        sc.settings().validate().expect("settings validate");
        assert_eq!(sc.field().target(), sc.mission.target);
        assert_eq!(sc.field().obstacles().len(), sc.obstacles.len());
        for p in [sc.mission.start, sc.mission.target] {
            assert!(sc.space.contains(&p));
            if let Some(c) = sc.field().clearance(&p) {
                assert!(
                    c.distance >= -1e-6,
                    "{}: start/target clear",
                    path.display()
                );
            }
        }
    }
    assert!(n >= 1);
}

#[test]
fn the_built_in_default_is_paper_example_1_from_b() {
    let d = scenario::builtin_default().expect("the default is valid");
    let f = scenario::load(&root().join("scenarios/paper-example1-b.toml")).expect("loads");
    assert_eq!(d.name, "paper-example1-b");
    assert_eq!(d.obstacles, f.obstacles);
    assert_eq!(d.mission, f.mission);
    assert_eq!(d.settings(), f.settings());
}

fn all_kinds() -> Scenario {
    scenario::load(&root().join("tests/data/all-kinds.toml")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_obstacle_kind_and_override_is_read() {
    let sc = all_kinds();
    let kinds: Vec<&str> = sc.obstacles.iter().map(|o| o.shape.kind()).collect();
    assert_eq!(
        kinds,
        ["cuboid", "ball", "cylinder", "convex", "compound", "mesh"]
    );
    let eps: Vec<f64> = sc.obstacles.iter().map(|o| o.repulsion.epsilon).collect();
    assert_eq!(eps, [30.0, 40.0, 30.0, 30.0, 30.0, 30.0]);
    assert!((sc.obstacles[2].repulsion.safety_distance - 20.0).abs() < 1e-15);
    assert!((sc.obstacles[5].repulsion.decay - 0.15).abs() < 1e-15);
    let g = sc.ground.as_ref().expect("ground");
    assert!((g.repulsion.epsilon - 10.0).abs() < 1e-15 && (g.repulsion.decay - 0.2).abs() < 1e-15);
    // C1 = sum_i eps_i l_i (docs/method.md section 7) over the obstacles and the ground.
    let c1: f64 =
        30.0 * 0.1 + 40.0 * 0.1 + 30.0 * 0.1 + 30.0 * 0.1 + 30.0 * 0.1 + 30.0 * 0.15 + 10.0 * 0.2;
    assert!((sc.field().repulsion_sum() - c1).abs() < 1e-12);
    let Shape::Mesh { triangles, .. } = &sc.obstacles[5].shape else {
        panic!("a mesh");
    };
    assert_eq!(triangles.len(), 12, "six quads, fanned into triangles");
    let names: Vec<&str> = sc
        .field()
        .obstacles()
        .iter()
        .map(|o| o.name().unwrap_or(""))
        .collect();
    assert_eq!(
        names,
        [
            "rotated-building",
            "threat",
            "silo",
            "pyramid",
            "l-building",
            "tower"
        ]
    );
}

#[test]
fn the_obj_tower_equals_the_cuboid_it_describes() {
    let sc = all_kinds();
    let mesh = &sc.field().obstacles()[5];
    let cuboid = Obstacle::cuboid(
        Vector3::new(410.0, 110.0, 30.0),
        Vector3::new(10.0, 10.0, 30.0),
        nalgebra::UnitQuaternion::identity(),
    )
    .expect("cuboid");
    for p in [
        Vector3::new(410.0, 90.0, 30.0),
        Vector3::new(440.0, 130.0, 70.0),
        Vector3::new(405.0, 112.0, 20.0),
        Vector3::new(395.0, 95.0, 61.0),
    ] {
        let (a, b) = (mesh.proximity(&p), cuboid.proximity(&p));
        assert!((a.signed_distance - b.signed_distance).abs() < 1e-9, "{p}");
        assert_eq!(a.inside, b.inside);
        assert!((a.point - b.point).norm() < 1e-9);
    }
}

#[test]
fn the_yawed_cuboid_is_rotated_by_degrees() {
    let sc = all_kinds();
    // Half extents (40, 20, 50) yawed 30 degrees: the long axis points along (cos 30, sin 30).
    let o = &sc.field().obstacles()[0];
    let c = Vector3::new(300.0, 300.0, 50.0);
    let long = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
    let side = Vector3::new(-long.y, long.x, 0.0);
    let a = o.proximity(&(c + long * 45.0));
    let b = o.proximity(&(c + side * 25.0));
    assert!(
        (a.signed_distance - 5.0).abs() < 1e-9,
        "{}",
        a.signed_distance
    );
    assert!(
        (b.signed_distance - 5.0).abs() < 1e-9,
        "{}",
        b.signed_distance
    );
}

#[test]
fn the_esri_grid_is_read_north_row_first() {
    let sc = all_kinds();
    // hill.asc: 30 m at (450, 150), built with XLLCENTER/YLLCENTER 0 and 50 m cells.
    let f: &Field = sc.field();
    let top = f.ground_height(450.0, 150.0).expect("over the grid");
    let mirrored = f.ground_height(450.0, 450.0).expect("over the grid");
    assert!((top - 30.0).abs() < 1e-9, "{top}");
    assert!(mirrored < 0.01, "{mirrored}");
    let Some(GroundShape::Terrain { grid, .. }) = sc.ground.as_ref().map(|g| &g.shape) else {
        panic!("a terrain");
    };
    assert_eq!((grid.rows, grid.cols), (13, 13));
    assert!(
        (grid.at(3, 9) - 30.0).abs() < 1e-9,
        "row 3 (y = 150), column 9 (x = 450)"
    );
}

#[test]
fn corner_and_center_registration_differ_by_half_a_cell() {
    let dir = tempfile::tempdir().expect("tempdir");
    let body = "ncols 3\nnrows 3\n{X} 0\n{Y} 0\ncellsize 300\n0 0 0\n0 0 0\n0 90 0\n";
    for (key_x, key_y, x0) in [
        ("xllcenter", "yllcenter", 0.0),
        ("XLLCORNER", "YllCorner", 150.0),
    ] {
        let text = body.replace("{X}", key_x).replace("{Y}", key_y);
        std::fs::write(dir.path().join("g.asc"), text).expect("write");
        let sc = from_str(
            &format!("{HEAD}[ground]\nkind = \"grid\"\nfile = \"g.asc\"\n"),
            dir.path(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let Some(GroundShape::Terrain { grid, .. }) = sc.ground.as_ref().map(|g| &g.shape) else {
            panic!("a terrain");
        };
        assert!((grid.x0 - x0).abs() < 1e-12 && (grid.y0 - x0).abs() < 1e-12);
        // The 90 m cell is the south row's middle: (x0 + 300, y0).
        let h = sc
            .field()
            .ground_height(x0 + 300.0, x0)
            .expect("over the grid");
        assert!((h - 90.0).abs() < 1e-9, "{key_x}: {h}");
    }
}

#[test]
fn peaks_are_sampled_from_the_formula() {
    let sc = from_str(
        &format!(
            "{HEAD}[ground]\nkind = \"peaks\"\nbase = 2.0\nresolution = 25.0\n\
             peaks = [{{ center = [300.0, 100.0], height = 60.0, sigma = [80.0, 120.0] }}, \
             {{ center = [100.0, 500.0], height = 30.0, sigma = [50.0, 50.0] }}]\n"
        ),
        &root(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let z = |x: f64, y: f64| {
        2.0 + 60.0 * (-((x - 300.0) / 80.0).powi(2) - ((y - 100.0) / 120.0).powi(2)).exp()
            + 30.0 * (-((x - 100.0) / 50.0).powi(2) - ((y - 500.0) / 50.0).powi(2)).exp()
    };
    for (x, y) in [
        (300.0, 100.0),
        (100.0, 500.0),
        (0.0, 0.0),
        (600.0, 600.0),
        (325.0, 75.0),
    ] {
        let h = sc.field().ground_height(x, y).expect("over the grid");
        assert!((h - z(x, y)).abs() < 1e-9, "({x}, {y}): {h} vs {}", z(x, y));
    }
}

#[test]
fn settings_map_every_planner_key() {
    // Every key that reaches `planner::Settings`, each away from its default.
    let text = r#"
name = "t"
[space]
min = [0.0, 0.0, 0.0]
max = [600.0, 600.0, 100.0]
[vehicle]
v_max = 41.0
a_max = 21.0
u_max = 0.3
control_bound = "paper-clip"
[mission]
start = [0.0, 300.0, 5.0]
target = [600.0, 600.0, 40.0]
start_velocity = [0.5, -0.25, 0.125]
arrive_tolerance = 2.5
terminal_velocity = "zero"
[planner]
dt = 0.5
alpha = 2.0
beta = 3.0
max_steps = 777
horizon = 120
linearisation = "sdc"
stuck_window_s = 45.0
max_iterations = 7
convergence_tolerance = 0.02
"#;
    let sc = from_str(text, &root()).unwrap_or_else(|e| panic!("{e}"));
    let expected = planner::Settings {
        dt: 0.5,
        alpha: 2.0,
        beta: 3.0,
        max_steps: 777,
        horizon: planner::Horizon::Fixed(120),
        u_max: 0.3,
        control_bound: planner::ControlBound::PaperClip,
        v_max: 41.0,
        a_max: 21.0,
        start_velocity: nalgebra::Vector3::new(0.5, -0.25, 0.125),
        arrive_tolerance: 2.5,
        terminal_velocity: planner::TerminalVelocity::Zero,
        stop_tolerance: planner::Settings::default().stop_tolerance,
        linearisation: planner::Linearisation::Sdc,
        stuck_window_s: 45.0,
        max_iterations: 7,
        convergence_tolerance: 0.02,
        parallel: true,
        memory_budget: planner::DEFAULT_MEMORY_BUDGET,
        start_time: 0.0,
        space: Some(apf_field::Bounds {
            min: nalgebra::Vector3::new(0.0, 0.0, 0.0),
            max: nalgebra::Vector3::new(600.0, 600.0, 100.0),
        }),
    };
    assert_eq!(sc.settings(), expected);
    // Every field of the settings is named above: a new one fails to compile here until it
    // is mapped and tested.
    sc.settings().validate().expect("valid");
}

#[test]
fn errors_name_the_nested_key_and_its_line() {
    let e = err(
        "[[obstacle]]\nkind = \"compound\"\nparts = [\n  { kind = \"ball\", center = [1.0, 1.0, 1.0], radius = 1.0 },\n  { kind = \"cuboid\", center = [9.0, 9.0, 9.0], half_extents = [-1.0, 1.0, 1.0] },\n]\n",
    );
    assert_eq!(
        e.key.as_deref(),
        Some("obstacle[0].parts[1].half_extents[0]")
    );
    assert_eq!(e.kind, ErrorKind::Invalid);
    // HEAD ends on line 8; the bad part is the fifth line of the obstacle.
    assert_eq!(e.position.as_ref().map(|p| p.line), Some(13));
    let e = err(
        "[[obstacle]]\nkind = \"cuboid\"\ncenter = [1.0, 1.0, 1.0]\nhalf_extents = [1.0, 1.0, 1.0]\nradius = 3.0\n",
    );
    assert_eq!(e.key.as_deref(), Some("obstacle[0].radius"));
    assert_eq!(e.kind, ErrorKind::Schema);
    assert!(e.message.contains("not a key of a cuboid"), "{}", e.message);
    let e = err("[[obstacle]]\nkind = \"ball\"\ncenter = [1.0, 1.0, 1.0]\n");
    assert!(e.message.contains("needs `radius`"), "{}", e.message);
    assert_eq!(e.key.as_deref(), Some("obstacle[0]"));
    let e = err("[[obstacle]]\nkind = \"pyramid\"\n");
    assert_eq!(e.key.as_deref(), Some("obstacle[0].kind"));
    assert!(e.message.contains("unknown variant"), "{}", e.message);
    let e = err("[[obstacle]]\ncenter = [1.0, 1.0, 1.0]\n");
    assert_eq!(
        e.key.as_deref(),
        Some("obstacle[0]"),
        "a missing key names its table"
    );
    assert!(e.message.contains("missing field `kind`"), "{}", e.message);
    let e = from_str("name = \"t\"\n", &root()).expect_err("no space");
    assert_eq!(e.key, None, "a missing top-level table names no key");
    let e = err("[planner]\nhorizon = \"sometimes\"\n");
    assert_eq!(e.key.as_deref(), Some("planner.horizon"));
    let e = err("[planner]\nhorizon = 0\n");
    assert_eq!(e.key.as_deref(), Some("planner.horizon"));
    let e = err("[planner]\nhorizon = 6000\n");
    assert!(e.message.contains("at most max_steps"), "{}", e.message);
    let e = err("[field]\ndamping = -0.2\n");
    assert_eq!(e.key.as_deref(), Some("field.damping"));
    let e = err("[ground]\nkind = \"plane\"\nresolution = 5.0\n");
    assert_eq!(e.key.as_deref(), Some("ground.resolution"));
    let e = from_str(
        &HEAD.replace("name = \"t\"", "name = \"../escape\""),
        &root(),
    )
    .expect_err("bad name");
    assert_eq!(e.key.as_deref(), Some("name"));
    let e = from_str(
        &HEAD.replace("start = [0.0, 300.0, 5.0]", "start = [-1.0, 300.0, 5.0]"),
        &root(),
    )
    .expect_err("outside");
    assert_eq!(e.key.as_deref(), Some("mission.start"));
}

#[test]
fn a_mesh_that_is_not_closed_is_rejected_with_its_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The tower without its top: an open surface.
    let open: String = std::fs::read_to_string(root().join("tests/data/tower.obj"))
        .expect("tower.obj")
        .lines()
        .filter(|l| *l != "f 5 6 7 8")
        .flat_map(|l| [l, "\n"])
        .collect();
    std::fs::write(dir.path().join("open.obj"), open).expect("write");
    let e = from_str(
        &format!("{HEAD}[[obstacle]]\nkind = \"mesh\"\nfile = \"open.obj\"\n"),
        dir.path(),
    )
    .expect_err("open mesh");
    assert_eq!(e.key.as_deref(), Some("obstacle[0].file"));
    assert!(e.message.contains("invalid triangle mesh"), "{}", e.message);
    assert!(e.message.contains("open.obj"), "{}", e.message);
}

/// Makes a FIFO at `path` with `mkfifo`.
#[cfg(unix)]
fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_being_opened() {
    // Opening a FIFO for reading blocks until a writer comes: each load below would hang
    // for ever if the loader opened it.
    let dir = tempfile::tempdir().expect("tempdir");
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let e = scenario::load(&fifo).expect_err("a FIFO scenario");
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(
        e.message
            .contains("is a FIFO (named pipe), not a regular file"),
        "{e}"
    );
    for (table, what) in [
        (
            "[[obstacle]]\nkind = \"mesh\"\nfile = \"pipe\"\n",
            "mesh file",
        ),
        ("[ground]\nkind = \"grid\"\nfile = \"pipe\"\n", "grid file"),
    ] {
        let e = from_str(&format!("{HEAD}{table}"), dir.path()).expect_err("a FIFO input");
        assert_eq!(e.kind, ErrorKind::Io);
        let shown = format!("the {what} `{}` is a FIFO (named pipe)", fifo.display());
        assert!(e.message.contains(&shown), "{e}");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn a_device_is_refused_not_read_until_memory_runs_out() {
    // /dev/zero reports a length of 0 and never ends.
    let e = scenario::load(Path::new("/dev/zero")).expect_err("a device scenario");
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(e.message.contains("is a device, not a regular file"), "{e}");
    let e = err("[[obstacle]]\nkind = \"mesh\"\nfile = \"/dev/zero\"\n");
    assert_eq!(e.key.as_deref(), Some("obstacle[0].file"));
    assert!(e.message.contains("`/dev/zero` is a device"), "{e}");
    let e = scenario::load(&root().join("tests")).expect_err("a folder");
    assert!(e.message.contains("is a folder"), "{e}");
}

#[test]
fn an_obstacle_counts_while_within_its_safety_distance_of_the_space() {
    // HEAD's space ends at x = 600; the default d0 is 30 m. A ball of radius 5 acts on the
    // space while its surface lies within 30 m of it: centre up to x = 635.
    let ball = |x: f64| {
        format!("[[obstacle]]\nkind = \"ball\"\ncenter = [{x}, 300.0, 50.0]\nradius = 5.0\n")
    };
    from_str(&format!("{HEAD}{}", ball(634.0)), &root()).unwrap_or_else(|e| panic!("{e}"));
    let e = err(&ball(636.0));
    assert_eq!(e.key.as_deref(), Some("obstacle[0]"));
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert!(
        e.message
            .contains("lies outside the space beyond its safety distance d0 = 30 m"),
        "{e}"
    );
    // A yawed box's extent is that of the rotated box: 45 degrees widens 10 m to 14.1 m.
    let cuboid = |x: f64| {
        format!(
            "[[obstacle]]\nkind = \"cuboid\"\ncenter = [{x}, 300.0, 50.0]\nhalf_extents = [10.0, 10.0, 10.0]\nrotation = [0.0, 0.0, 45.0]\n"
        )
    };
    from_str(&format!("{HEAD}{}", cuboid(644.0)), &root()).unwrap_or_else(|e| panic!("{e}"));
    assert!(err(&cuboid(645.0)).message.contains("lies outside"));
}

#[test]
fn counts_of_one_are_written_in_the_singular() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(
        dir.path().join("one.asc"),
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 400\n7\n",
    )
    .expect("write");
    std::fs::write(dir.path().join("one.obj"), "v 0 0 0\nf 1 2 3\n").expect("write");
    let e = from_str(
        &format!("{HEAD}[ground]\nkind = \"grid\"\nfile = \"one.asc\"\n"),
        dir.path(),
    )
    .expect_err("one value");
    assert!(e.message.contains(": 1 value, expected"), "{e}");
    let e = from_str(
        &format!("{HEAD}[[obstacle]]\nkind = \"mesh\"\nfile = \"one.obj\"\n"),
        dir.path(),
    )
    .expect_err("one vertex");
    assert!(e.message.contains("(the file has 1 vertex so far)"), "{e}");
}
