//! The mission readers name what is wrong: a JSON path for a `.plan`, a line for a `.waypoints`.

use mission::MissionError;
use mission::qgc_plan::{parse_plan, write_plan};
use mission::wpl::{parse_wpl, write_wpl};

use crate::files::small_mission;

fn plan_error_path(text: &str) -> String {
    match parse_plan(text) {
        Err(MissionError::Plan { path, .. }) => path,
        other => panic!("expected a plan error, got {other:?}"),
    }
}

#[test]
fn plan_reader_names_what_is_wrong() {
    let good = write_plan(&small_mission()).unwrap();
    assert_eq!(plan_error_path("not json"), "");
    assert_eq!(plan_error_path("[]"), "");
    assert_eq!(
        plan_error_path(&good.replace("\"Plan\"", "\"Mission\"")),
        "fileType"
    );
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        w.to_string()
    };
    let t = edit(&|w| {
        w["mission"]
            .as_object_mut()
            .unwrap()
            .remove("plannedHomePosition");
    });
    assert_eq!(plan_error_path(&t), "mission.plannedHomePosition");
    let t = edit(&|w| {
        w.as_object_mut().unwrap().remove("groundStation");
    });
    assert_eq!(plan_error_path(&t), "groundStation");
    let t = edit(&|w| w["groundStation"] = 3.into());
    assert_eq!(plan_error_path(&t), "groundStation");
    let t = edit(&|w| w["mission"]["items"][1]["params"] = serde_json::json!([0, 0, 0]));
    assert_eq!(plan_error_path(&t), "mission.items[1].params");
    let t = edit(&|w| w["mission"]["items"][2]["params"][4] = serde_json::Value::Null);
    assert_eq!(plan_error_path(&t), "mission.items[2].params[4]");
    let t = edit(&|w| w["mission"]["items"][0]["type"] = "ComplexItem".into());
    assert_eq!(plan_error_path(&t), "mission.items[0].type");
    let t = edit(&|w| w["mission"]["version"] = 1.into());
    assert_eq!(plan_error_path(&t), "mission.version");
    let t = edit(&|w| w["mission"]["items"][1]["command"] = 19.into());
    assert!(matches!(
        parse_plan(&t),
        Err(MissionError::UnsupportedItem {
            index: 1,
            what: "command",
            value: 19
        })
    ));
    let t = edit(&|w| w["mission"]["items"][1]["frame"] = 10.into());
    assert!(matches!(
        parse_plan(&t),
        Err(MissionError::UnsupportedItem {
            index: 1,
            what: "frame",
            value: 10
        })
    ));
    let t = edit(&|w| w["mission"]["items"][1]["params"][4] = 95.0.into());
    assert!(matches!(
        parse_plan(&t),
        Err(MissionError::OutOfRange { .. })
    ));
    // Frame 0 (above mean sea level) is read relative to home.
    let t = edit(&|w| {
        w["mission"]["items"][1]["frame"] = 0.into();
        w["mission"]["items"][1]["params"][6] = 503.5.into();
    });
    assert_eq!(parse_plan(&t).unwrap().items[1].rel_alt_m, 15.5);
}

fn wpl_error_line(text: &str) -> usize {
    match parse_wpl(text) {
        Err(MissionError::Wpl { line, .. }) => line,
        other => panic!("expected a WPL error, got {other:?}"),
    }
}

#[test]
fn wpl_reader_names_the_line() {
    let good = write_wpl(&small_mission()).unwrap();
    assert_eq!(wpl_error_line(""), 1);
    assert_eq!(wpl_error_line("QGC WPL 120\n"), 1);
    assert_eq!(wpl_error_line("QGC WPL 110\n"), 1);
    let lines: Vec<&str> = good.lines().collect();
    let with = |k: usize, line: &str| {
        let mut l = lines.clone();
        l[k] = line;
        l.join("\n")
    };
    assert_eq!(wpl_error_line(&with(2, "1\t0\t3\t22\t0")), 3);
    assert_eq!(
        wpl_error_line(&with(3, &lines[3].replace("47.398600000", "north"))),
        4
    );
    assert_eq!(
        wpl_error_line(&with(3, &lines[3].replace("47.398600000", "inf"))),
        4
    );
    assert_eq!(wpl_error_line(&with(3, &lines[3].replacen('2', "7", 1))), 4);
    assert_eq!(
        wpl_error_line(&with(1, &lines[1].replacen("\t0\t16", "\t3\t16", 1))),
        2
    );
    assert_eq!(
        wpl_error_line(&with(
            4,
            &lines[4]
                .replace("\t1\n", "\t2\n")
                .replace("20.250\t1", "20.250\t2")
        )),
        5
    );
    assert!(matches!(
        parse_wpl(&with(3, &lines[3].replace("\t16\t", "\t20\t"))),
        Err(MissionError::UnsupportedItem {
            index: 1,
            what: "command",
            value: 20
        })
    ));
    // CRLF line ends and spaces between fields are read.
    let crlf = good.replace('\n', "\r\n").replace('\t', " ");
    assert_eq!(parse_wpl(&crlf).unwrap(), parse_wpl(&good).unwrap());
}
