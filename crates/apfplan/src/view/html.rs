//! The page: `template.html` with the data, three.js and the viewer's script inlined.
//!
//! A module loaded from `file://` cannot import another file, so every module travels as the
//! text of an inert `<script type="text/plain">` element; a small loader in the page turns
//! each into a `blob:` URL, rewriting the import specifiers (`./three.core.min.js` in
//! three.js's module, `three` in OrbitControls and the viewer) to the URLs of the modules
//! already made, and imports the viewer's.

use super::ViewData;

/// three.js's core (vendored, `assets/three/`).
const THREE_CORE: &str = include_str!("../../assets/three/three.core.min.js");
/// three.js's module, which imports the core as `./three.core.min.js`.
const THREE_MODULE: &str = include_str!("../../assets/three/three.module.min.js");
/// three.js's orbit controls, which import `three`.
const ORBIT_CONTROLS: &str = include_str!("../../assets/three/OrbitControls.js");
/// three.js's licence, shown in a comment of the page.
const THREE_LICENSE: &str = include_str!("../../assets/three/LICENSE");

/// The page around the inlined parts.
const TEMPLATE: &str = include_str!("template.html");

/// The viewer's script, one module made of these files in this order.
const APP: [&str; 3] = [
    include_str!("js/shapes.js"),
    include_str!("js/layers.js"),
    include_str!("js/main.js"),
];

/// The placeholders of [`TEMPLATE`], in the order they appear.
const SLOTS: [&str; 7] = [
    "{{TITLE}}",
    "{{LICENSE}}",
    "{{DATA}}",
    "{{THREE_CORE}}",
    "{{THREE_MODULE}}",
    "{{ORBIT_CONTROLS}}",
    "{{APP}}",
];

/// JSON text safe inside a `<script>` element: `</` is written `<\/` (the same string to a
/// JSON parser; it can only occur inside strings).
fn script_safe_json(data: &ViewData) -> String {
    serde_json::to_string(data)
        .unwrap_or_else(|_| "null".into())
        .replace("</", "<\\/")
}

/// Text safe in HTML character data.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The whole page for `data`.
pub fn page(data: &ViewData) -> String {
    let app = APP.concat();
    let license = THREE_LICENSE.replace("--", "- -");
    let fills: [&str; 7] = [
        &escape(&data.scenario),
        &license,
        &script_safe_json(data),
        THREE_CORE,
        THREE_MODULE,
        ORBIT_CONTROLS,
        &app,
    ];
    let mut out =
        String::with_capacity(TEMPLATE.len() + fills.iter().map(|f| f.len()).sum::<usize>());
    let mut rest = TEMPLATE;
    for (slot, fill) in SLOTS.iter().zip(fills) {
        let Some(at) = rest.find(slot) else {
            // The template is compiled in and a test pins every slot.
            continue;
        };
        out.push_str(&rest[..at]);
        out.push_str(fill);
        rest = &rest[at + slot.len()..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_slot_is_in_the_template_once_and_in_order() {
        let mut from = 0;
        for slot in SLOTS {
            assert_eq!(TEMPLATE.matches(slot).count(), 1, "{slot}");
            let at = TEMPLATE[from..].find(slot).expect("in order") + from;
            from = at + slot.len();
        }
    }

    #[test]
    fn no_inlined_text_ends_its_script_element() {
        for (name, text) in [
            ("three.core.min.js", THREE_CORE),
            ("three.module.min.js", THREE_MODULE),
            ("OrbitControls.js", ORBIT_CONTROLS),
            ("viewer", &APP.concat()),
        ] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script"), "{name} holds </script");
            assert!(!lower.contains("<!--"), "{name} holds <!--");
        }
    }

    #[test]
    fn the_specifiers_the_loader_rewrites_are_there() {
        // The loader in template.html replaces exactly these.
        assert_eq!(THREE_MODULE.matches("\"./three.core.min.js\"").count(), 2);
        assert_eq!(ORBIT_CONTROLS.matches("from 'three';").count(), 1);
        assert_eq!(APP.concat().matches("from 'three';").count(), 1);
        assert_eq!(
            APP.concat()
                .matches("from 'three/addons/controls/OrbitControls.js';")
                .count(),
            1
        );
    }

    #[test]
    fn json_in_the_page_cannot_close_its_element_and_reads_back_the_same() {
        let data = ViewData {
            version: 1,
            scenario: "a</script>b".into(),
            description: "<!-- x -->".into(),
            space: [[0.0; 3], [1.0; 3]],
            start: [0.0; 3],
            target: [1.0; 3],
            u_max: 0.1,
            obstacles: Vec::new(),
            ground: None,
            plans: Vec::new(),
            uavs: Vec::new(),
            movers: Vec::new(),
            sensor_range: None,
            closest_approach: None,
            swarm: None,
        };
        let text = script_safe_json(&data);
        assert!(!text.contains("</"), "{text}");
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, serde_json::to_value(&data).unwrap());
        assert!(!page(&data).contains("a</script>b"));
    }
}
