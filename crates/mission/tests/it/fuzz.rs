//! The readers never panic: random bytes, and valid files cut short or with one byte
//! changed, give a mission or a typed error.

use mission::geo::Geodetic;
use mission::qgc_plan::{parse_plan, write_plan};
use mission::srtm::{SrtmTile, parse_tile_name};
use mission::wpl::{parse_wpl, write_wpl};
use mission::{Command, Mission, MissionItem};
use proptest::prelude::*;

fn mission() -> Mission {
    Mission {
        home: Geodetic::new(-33.86, 151.21, 12.0).unwrap(),
        items: vec![
            MissionItem::new(Command::Takeoff, -33.86, 151.21, 30.0),
            MissionItem::new(Command::Waypoint, -33.859, 151.2115, 42.5),
            MissionItem::new(Command::Land, -33.859, 151.2115, 0.0),
        ],
        firmware_type: 3,
        vehicle_type: 2,
        cruise_speed: 15.0,
        hover_speed: 5.0,
    }
}

/// Every outcome is fine but a panic; a mission read back is valid.
fn check(result: Result<Mission, mission::MissionError>) {
    if let Ok(m) = result {
        assert!(m.validate().is_ok());
    }
}

/// A text with one byte replaced (kept as UTF-8 by replacing with an ASCII byte).
fn mutate(text: &str, at: usize, byte: u8) -> String {
    let mut b = text.as_bytes().to_vec();
    let k = at % b.len();
    b[k] = byte;
    String::from_utf8_lossy(&b).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        check(parse_plan(&text));
        check(parse_wpl(&text));
        let _ = parse_tile_name(&text);
        prop_assert!(SrtmTile::from_bytes("N00E000.hgt", &bytes).is_err());
        let mut wpl = String::from("QGC WPL 110\n");
        wpl.push_str(&text);
        check(parse_wpl(&wpl));
    }

    #[test]
    fn valid_files_cut_short(cut in 0usize..4000) {
        let plan = write_plan(&mission()).unwrap();
        let wpl = write_wpl(&mission()).unwrap();
        check(parse_plan(&plan[..cut.min(plan.len())]));
        check(parse_wpl(&wpl[..cut.min(wpl.len())]));
    }

    #[test]
    fn valid_files_with_one_byte_changed(at in 0usize..10_000, byte in 0u8..128) {
        check(parse_plan(&mutate(&write_plan(&mission()).unwrap(), at, byte)));
        check(parse_wpl(&mutate(&write_wpl(&mission()).unwrap(), at, byte)));
    }

    #[test]
    fn random_numbers_in_a_wpl_row(fields in prop::collection::vec("-?[0-9]{0,4}(\\.[0-9]{0,3})?|nan|inf|1e400", 12)) {
        let home = "0\t1\t0\t16\t0\t0\t0\t0\t1.0\t2.0\t3.0\t1";
        let text = format!("QGC WPL 110\n{home}\n{}\n", fields.join("\t"));
        check(parse_wpl(&text));
    }

    #[test]
    fn random_json_values_in_a_plan(key in 0usize..6, value in prop_oneof![
        Just(serde_json::Value::Null),
        any::<bool>().prop_map(serde_json::Value::from),
        any::<i64>().prop_map(serde_json::Value::from),
        any::<f64>().prop_map(serde_json::Value::from),
        "[a-z]{0,5}".prop_map(serde_json::Value::from),
        Just(serde_json::json!([1, 2])),
        Just(serde_json::json!({})),
    ]) {
        let mut v: serde_json::Value = serde_json::from_str(&write_plan(&mission()).unwrap()).unwrap();
        match key {
            0 => v["mission"]["plannedHomePosition"][1] = value,
            1 => v["mission"]["items"][1]["params"][4] = value,
            2 => v["mission"]["items"][0]["command"] = value,
            3 => v["mission"]["items"][2]["frame"] = value,
            4 => v["mission"]["hoverSpeed"] = value,
            _ => v["mission"]["items"] = value,
        }
        check(parse_plan(&v.to_string()));
    }
}
