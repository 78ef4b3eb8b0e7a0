//! The default options reproduce the bytes the generators wrote before they took options.
//!
//! The FNV-1a 64 hashes below were computed from the generators' output before any option
//! existed (commit 962ab3d, "CI: the property tests' cases from a fixed seed", the last one
//! before options), for seeds 0, 1 and 2026 and indices 0 to 3 of every family and kind; the
//! default options must give those bytes. A static family's whole text is pinned; a traffic
//! or swarm scene's text but its comment lines and its `description` (which now carry its
//! certificate), so everything the loader builds a world from is pinned for every kind.

use crate::swarm::SwarmKind;
use crate::traffic::Traffic;
use crate::{Family, generate};

/// FNV-1a, 64 bits.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The text but its comment lines and its `description`.
fn body(text: &str) -> String {
    let keep = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("description = "));
    keep.fold(String::new(), |mut out, l| {
        out.push_str(l);
        out.push('\n');
        out
    })
}

/// `(name, hash)` pairs.
type Hashes = Vec<(String, u64)>;

const SEEDS: [u64; 3] = [0, 1, 2026];

/// `(name, hash)` of every pinned scene: static families whole, moving kinds by [`body`].
fn all() -> (Hashes, Hashes) {
    let (mut whole, mut bodies) = (Vec::new(), Vec::new());
    for seed in SEEDS {
        for index in 0..4 {
            for f in Family::ALL {
                let g = generate(f, seed, index);
                whole.push((g.name, fnv(g.toml.as_bytes())));
            }
            for t in Traffic::ALL {
                let g = crate::traffic::generate(t, seed, index);
                bodies.push((g.name, fnv(body(&g.toml).as_bytes())));
            }
            for k in SwarmKind::ALL {
                let g = crate::swarm::generate(k, seed, index);
                bodies.push((g.name, fnv(body(&g.toml).as_bytes())));
            }
        }
    }
    (whole, bodies)
}

/// `(name, FNV-1a 64 of the text)` of the static families, before options.
const WHOLE: [(&str, u64); 60] = [
    ("city-s0-i0", 0x0b32_c124_b92e_7e69),
    ("forest-s0-i0", 0x542d_4783_3658_374a),
    ("terrain-s0-i0", 0x2c0a_f255_b09b_5f68),
    ("trap-s0-i0", 0x3d24_3d97_2d75_7cbb),
    ("mixed-s0-i0", 0x7e5d_a9c0_5162_1fd1),
    ("city-s0-i1", 0x3b9b_bb9a_d43c_4282),
    ("forest-s0-i1", 0x5788_41d9_c28b_6fe4),
    ("terrain-s0-i1", 0xc9eb_be42_b7ca_6201),
    ("trap-s0-i1", 0xd92e_d585_d3ef_f5bd),
    ("mixed-s0-i1", 0xbd5c_58ab_8c86_639c),
    ("city-s0-i2", 0xe4e5_8545_2594_97be),
    ("forest-s0-i2", 0x847b_ddd2_3344_3a68),
    ("terrain-s0-i2", 0xf55a_96e7_e882_4b15),
    ("trap-s0-i2", 0x106e_932d_3ce1_e8bd),
    ("mixed-s0-i2", 0x4ee6_2b5e_dced_c2c5),
    ("city-s0-i3", 0x6a02_d408_1c3d_05d4),
    ("forest-s0-i3", 0x1d44_d3ba_2c03_31ee),
    ("terrain-s0-i3", 0x235e_e74a_2dbd_74e5),
    ("trap-s0-i3", 0xf2ee_99ab_4130_cccc),
    ("mixed-s0-i3", 0xd6d0_3828_c66b_2b24),
    ("city-s1-i0", 0x43f0_2425_45db_750b),
    ("forest-s1-i0", 0xc504_c41f_cfbf_cd1f),
    ("terrain-s1-i0", 0x0ef6_f195_9fbd_cbd3),
    ("trap-s1-i0", 0xfd5f_37f4_ac78_cad6),
    ("mixed-s1-i0", 0x2ff7_b199_44bc_3c8d),
    ("city-s1-i1", 0x1c79_98ae_c147_6a22),
    ("forest-s1-i1", 0xf752_5b14_2920_fd19),
    ("terrain-s1-i1", 0x8069_6e19_7c35_26e9),
    ("trap-s1-i1", 0x342c_0050_3ff7_12d6),
    ("mixed-s1-i1", 0xd220_4724_6e1d_a94a),
    ("city-s1-i2", 0xc561_2ed3_b9c1_3925),
    ("forest-s1-i2", 0x5d53_a2d4_00d8_84e1),
    ("terrain-s1-i2", 0x89f9_a248_f7d8_5b03),
    ("trap-s1-i2", 0xc962_7ed9_e473_cc1b),
    ("mixed-s1-i2", 0x86e0_dbfe_e50f_16de),
    ("city-s1-i3", 0x54d5_a2c3_ff73_a21a),
    ("forest-s1-i3", 0x40fd_1bf6_b7bb_c85b),
    ("terrain-s1-i3", 0xd08f_fd0f_abff_9142),
    ("trap-s1-i3", 0x84a6_eca3_dd26_8472),
    ("mixed-s1-i3", 0xb3b5_efd7_4153_d498),
    ("city-s2026-i0", 0xf18d_96c0_a065_4c9f),
    ("forest-s2026-i0", 0x24a4_a9ae_e996_164e),
    ("terrain-s2026-i0", 0x26b2_c617_5533_d87d),
    ("trap-s2026-i0", 0x15c2_773e_e4c7_2bf1),
    ("mixed-s2026-i0", 0x5f04_fa8f_1e72_846b),
    ("city-s2026-i1", 0x79e0_6d42_e666_aae9),
    ("forest-s2026-i1", 0xf4c2_e072_6c7c_c1d7),
    ("terrain-s2026-i1", 0x7bff_c38f_c163_b56a),
    ("trap-s2026-i1", 0x21c2_bc13_34a7_1703),
    ("mixed-s2026-i1", 0xef88_3ee3_74ba_8eeb),
    ("city-s2026-i2", 0x09ed_4ea8_16a6_ee93),
    ("forest-s2026-i2", 0x0a11_aab5_2432_c988),
    ("terrain-s2026-i2", 0x075c_f249_04d1_b0a0),
    ("trap-s2026-i2", 0x2274_9c7b_110b_80c6),
    ("mixed-s2026-i2", 0xb8b3_b7a1_9b19_019b),
    ("city-s2026-i3", 0xd8a0_1a01_3fcd_b3db),
    ("forest-s2026-i3", 0xb230_8138_4d08_c8e1),
    ("terrain-s2026-i3", 0xb25f_576a_fba0_ffde),
    ("trap-s2026-i3", 0x948b_bba8_e17f_a3d3),
    ("mixed-s2026-i3", 0xdb6e_31dc_5ffa_3b63),
];

/// `(name, FNV-1a 64 of the body)` of the traffic and swarm kinds, before options.
const BODIES: [(&str, u64); 60] = [
    ("traffic-city-s0-i0", 0x9538_ab75_456b_43a5),
    ("traffic-open-s0-i0", 0x0a55_1ee8_7018_1573),
    ("traffic-platoon-s0-i0", 0x3b4d_1e33_491a_cc83),
    ("swarm-city-s0-i0", 0x7094_3264_e834_3819),
    ("swarm-terrain-s0-i0", 0x7f41_8649_6f06_564b),
    ("traffic-city-s0-i1", 0x761b_9a78_0d41_9c22),
    ("traffic-open-s0-i1", 0x5af9_3b8e_f9e7_44f1),
    ("traffic-platoon-s0-i1", 0xf07a_b8ba_6503_587b),
    ("swarm-city-s0-i1", 0xc968_a86f_1e2a_e68a),
    ("swarm-terrain-s0-i1", 0x7f27_df4d_b481_2c1c),
    ("traffic-city-s0-i2", 0xb5a8_beaf_7bb5_333e),
    ("traffic-open-s0-i2", 0x8398_000d_447f_03e4),
    ("traffic-platoon-s0-i2", 0x434b_1aa3_684c_e6af),
    ("swarm-city-s0-i2", 0x252c_a925_f378_d92c),
    ("swarm-terrain-s0-i2", 0xf649_1a2b_65a9_0f53),
    ("traffic-city-s0-i3", 0x1e65_1c84_d71a_3ba2),
    ("traffic-open-s0-i3", 0x12bb_33ab_6997_d71b),
    ("traffic-platoon-s0-i3", 0xa63e_6533_d961_84a3),
    ("swarm-city-s0-i3", 0x5d83_c72b_b9c8_1820),
    ("swarm-terrain-s0-i3", 0x3c9a_6e0f_e6cf_dcc5),
    ("traffic-city-s1-i0", 0x3908_47ab_c100_b9ab),
    ("traffic-open-s1-i0", 0x98d1_b72f_a48c_8087),
    ("traffic-platoon-s1-i0", 0xf5dd_62b0_6b72_aded),
    ("swarm-city-s1-i0", 0x378b_aa3f_6901_1876),
    ("swarm-terrain-s1-i0", 0xa2f3_fc29_77dd_6e13),
    ("traffic-city-s1-i1", 0xa467_aaaa_ebcc_2244),
    ("traffic-open-s1-i1", 0xbbc8_780e_b4dc_b95d),
    ("traffic-platoon-s1-i1", 0xb871_2532_322c_1dcc),
    ("swarm-city-s1-i1", 0xfd40_bd6a_2c5e_cf82),
    ("swarm-terrain-s1-i1", 0x8727_92e6_fd03_b170),
    ("traffic-city-s1-i2", 0xbbf2_b17f_20c0_fd56),
    ("traffic-open-s1-i2", 0x3642_7ebe_65c5_903d),
    ("traffic-platoon-s1-i2", 0x48b4_eb6f_5f5b_22aa),
    ("swarm-city-s1-i2", 0xd39b_de4c_ce0b_ec85),
    ("swarm-terrain-s1-i2", 0xcf86_0302_ef1f_b1ef),
    ("traffic-city-s1-i3", 0x1aee_00f6_9869_7b36),
    ("traffic-open-s1-i3", 0xe568_c2e5_0440_e40e),
    ("traffic-platoon-s1-i3", 0xd1ea_f4ef_c15a_ba22),
    ("swarm-city-s1-i3", 0x8d27_6119_63d3_47b2),
    ("swarm-terrain-s1-i3", 0x0959_7603_5b44_799c),
    ("traffic-city-s2026-i0", 0x5db8_ec26_13bf_ee41),
    ("traffic-open-s2026-i0", 0x9ac6_505e_304b_8ca1),
    ("traffic-platoon-s2026-i0", 0x1b71_edbc_997b_891a),
    ("swarm-city-s2026-i0", 0x73c8_1df1_d092_a894),
    ("swarm-terrain-s2026-i0", 0x009f_d60f_5308_5a04),
    ("traffic-city-s2026-i1", 0xe68b_b414_53f8_c91b),
    ("traffic-open-s2026-i1", 0xecf2_e3b4_6c6b_ca7c),
    ("traffic-platoon-s2026-i1", 0xb092_aba3_3b35_a9ef),
    ("swarm-city-s2026-i1", 0x21b4_0a38_8514_caab),
    ("swarm-terrain-s2026-i1", 0xb2e0_4273_92b7_8de1),
    ("traffic-city-s2026-i2", 0xb5f2_ef42_ebe1_57bb),
    ("traffic-open-s2026-i2", 0xcf91_b281_875b_aee6),
    ("traffic-platoon-s2026-i2", 0x873d_7f6f_a2b6_fa5e),
    ("swarm-city-s2026-i2", 0xae31_f9b5_54f9_6e49),
    ("swarm-terrain-s2026-i2", 0xfb9b_7b52_c9f4_05c6),
    ("traffic-city-s2026-i3", 0x2deb_f49e_9f4b_7f81),
    ("traffic-open-s2026-i3", 0x13e3_37dd_7c05_d5a6),
    ("traffic-platoon-s2026-i3", 0xdd37_1c6d_4be5_49ee),
    ("swarm-city-s2026-i3", 0x5e8b_c55a_953e_bdab),
    ("swarm-terrain-s2026-i3", 0x22aa_59bf_03fc_b9ac),
];

#[test]
fn the_default_options_give_the_bytes_of_the_generators_before_options() {
    let (whole, bodies) = all();
    for (now, pinned) in [(whole, &WHOLE), (bodies, &BODIES)] {
        assert_eq!(now.len(), pinned.len());
        for ((name, hash), (pinned_name, pinned)) in now.iter().zip(pinned) {
            assert_eq!(name, pinned_name);
            assert_eq!(hash, pinned, "{name}: other bytes than before options");
        }
    }
}
