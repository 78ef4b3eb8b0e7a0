//! The default options reproduce the bytes the generators wrote before they took options.
//!
//! The FNV-1a 64 hashes below were computed from the generators' output before any option
//! existed (commit 962ab3d, "CI: the property tests' cases from a fixed seed", the last one
//! before options), for seeds 0, 1 and 2026 and indices 0 to 3 of every family and kind; the
//! default options must give those bytes.

use crate::swarm::SwarmKind;
use crate::traffic::Traffic;
use crate::{Family, generate};

/// FNV-1a, 64 bits.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

const SEEDS: [u64; 3] = [0, 1, 2026];

fn all() -> Vec<(String, u64)> {
    let mut out = Vec::new();
    for seed in SEEDS {
        for index in 0..4 {
            for f in Family::ALL {
                let g = generate(f, seed, index);
                out.push((g.name, fnv(g.toml.as_bytes())));
            }
            for t in Traffic::ALL {
                let g = crate::traffic::generate(t, seed, index);
                out.push((g.name, fnv(g.toml.as_bytes())));
            }
            for k in SwarmKind::ALL {
                let g = crate::swarm::generate(k, seed, index);
                out.push((g.name, fnv(g.toml.as_bytes())));
            }
        }
    }
    out
}

/// `(name, FNV-1a 64 of the text)`, from the generators before they took options.
const PINNED: [(&str, u64); 120] = [
    ("city-s0-i0", 0x0b32_c124_b92e_7e69),
    ("forest-s0-i0", 0x542d_4783_3658_374a),
    ("terrain-s0-i0", 0x2c0a_f255_b09b_5f68),
    ("trap-s0-i0", 0x3d24_3d97_2d75_7cbb),
    ("mixed-s0-i0", 0x7e5d_a9c0_5162_1fd1),
    ("traffic-city-s0-i0", 0xa9a0_cf1d_91f5_4f0c),
    ("traffic-open-s0-i0", 0x0d6a_dff3_1a1f_c030),
    ("traffic-platoon-s0-i0", 0xb2dc_d17d_b324_09ce),
    ("swarm-city-s0-i0", 0x0367_c0ec_3631_81a1),
    ("swarm-terrain-s0-i0", 0x24f0_f7dc_70ae_ceef),
    ("city-s0-i1", 0x3b9b_bb9a_d43c_4282),
    ("forest-s0-i1", 0x5788_41d9_c28b_6fe4),
    ("terrain-s0-i1", 0xc9eb_be42_b7ca_6201),
    ("trap-s0-i1", 0xd92e_d585_d3ef_f5bd),
    ("mixed-s0-i1", 0xbd5c_58ab_8c86_639c),
    ("traffic-city-s0-i1", 0x5c7a_b38e_4a40_2be3),
    ("traffic-open-s0-i1", 0xe7e7_3bc0_dfc7_23c4),
    ("traffic-platoon-s0-i1", 0xb847_76d1_7c4d_4754),
    ("swarm-city-s0-i1", 0xacdb_42c3_44c5_9ba0),
    ("swarm-terrain-s0-i1", 0xdbb1_a3f3_28e8_034e),
    ("city-s0-i2", 0xe4e5_8545_2594_97be),
    ("forest-s0-i2", 0x847b_ddd2_3344_3a68),
    ("terrain-s0-i2", 0xf55a_96e7_e882_4b15),
    ("trap-s0-i2", 0x106e_932d_3ce1_e8bd),
    ("mixed-s0-i2", 0x4ee6_2b5e_dced_c2c5),
    ("traffic-city-s0-i2", 0xaf01_9d1a_3433_0c05),
    ("traffic-open-s0-i2", 0xe3ba_61c4_d2a0_9885),
    ("traffic-platoon-s0-i2", 0x1126_b780_72f7_e7f0),
    ("swarm-city-s0-i2", 0x1990_c64f_061c_ce60),
    ("swarm-terrain-s0-i2", 0x7d34_249a_c60b_c623),
    ("city-s0-i3", 0x6a02_d408_1c3d_05d4),
    ("forest-s0-i3", 0x1d44_d3ba_2c03_31ee),
    ("terrain-s0-i3", 0x235e_e74a_2dbd_74e5),
    ("trap-s0-i3", 0xf2ee_99ab_4130_cccc),
    ("mixed-s0-i3", 0xd6d0_3828_c66b_2b24),
    ("traffic-city-s0-i3", 0xc5d5_13a4_37cd_77e3),
    ("traffic-open-s0-i3", 0x18c9_d6b1_f420_e4a6),
    ("traffic-platoon-s0-i3", 0x29ad_a57d_863c_62d4),
    ("swarm-city-s0-i3", 0x0d97_abbd_2b43_3646),
    ("swarm-terrain-s0-i3", 0x78c7_1d84_f237_1093),
    ("city-s1-i0", 0x43f0_2425_45db_750b),
    ("forest-s1-i0", 0xc504_c41f_cfbf_cd1f),
    ("terrain-s1-i0", 0x0ef6_f195_9fbd_cbd3),
    ("trap-s1-i0", 0xfd5f_37f4_ac78_cad6),
    ("mixed-s1-i0", 0x2ff7_b199_44bc_3c8d),
    ("traffic-city-s1-i0", 0xf014_19dd_79d1_7458),
    ("traffic-open-s1-i0", 0xe6e7_0603_06b9_0b78),
    ("traffic-platoon-s1-i0", 0xf9d8_132c_0b06_2008),
    ("swarm-city-s1-i0", 0x7cfe_b701_b9ef_3920),
    ("swarm-terrain-s1-i0", 0xf384_ef03_cbc5_db7d),
    ("city-s1-i1", 0x1c79_98ae_c147_6a22),
    ("forest-s1-i1", 0xf752_5b14_2920_fd19),
    ("terrain-s1-i1", 0x8069_6e19_7c35_26e9),
    ("trap-s1-i1", 0x342c_0050_3ff7_12d6),
    ("mixed-s1-i1", 0xd220_4724_6e1d_a94a),
    ("traffic-city-s1-i1", 0x1290_06f7_69f1_e11d),
    ("traffic-open-s1-i1", 0xa5df_f71c_b883_63ce),
    ("traffic-platoon-s1-i1", 0x8bca_2294_a5a3_dc0d),
    ("swarm-city-s1-i1", 0xee17_2f06_b043_df1e),
    ("swarm-terrain-s1-i1", 0xa19c_0e5b_b1f9_1ca0),
    ("city-s1-i2", 0xc561_2ed3_b9c1_3925),
    ("forest-s1-i2", 0x5d53_a2d4_00d8_84e1),
    ("terrain-s1-i2", 0x89f9_a248_f7d8_5b03),
    ("trap-s1-i2", 0xc962_7ed9_e473_cc1b),
    ("mixed-s1-i2", 0x86e0_dbfe_e50f_16de),
    ("traffic-city-s1-i2", 0x3fcc_a257_b909_0383),
    ("traffic-open-s1-i2", 0xb380_10a3_8d9c_f5bc),
    ("traffic-platoon-s1-i2", 0x1e2f_9a1b_d485_e645),
    ("swarm-city-s1-i2", 0x3782_41b4_4960_e1a7),
    ("swarm-terrain-s1-i2", 0x3ce4_2362_248e_11c5),
    ("city-s1-i3", 0x54d5_a2c3_ff73_a21a),
    ("forest-s1-i3", 0x40fd_1bf6_b7bb_c85b),
    ("terrain-s1-i3", 0xd08f_fd0f_abff_9142),
    ("trap-s1-i3", 0x84a6_eca3_dd26_8472),
    ("mixed-s1-i3", 0xb3b5_efd7_4153_d498),
    ("traffic-city-s1-i3", 0x34b7_201e_36ea_dc0d),
    ("traffic-open-s1-i3", 0x1d2f_f2f5_48ec_4945),
    ("traffic-platoon-s1-i3", 0x33e3_50e2_6ee7_95f9),
    ("swarm-city-s1-i3", 0x68bf_f8ad_f36f_29c2),
    ("swarm-terrain-s1-i3", 0xa294_ecbb_82c6_5088),
    ("city-s2026-i0", 0xf18d_96c0_a065_4c9f),
    ("forest-s2026-i0", 0x24a4_a9ae_e996_164e),
    ("terrain-s2026-i0", 0x26b2_c617_5533_d87d),
    ("trap-s2026-i0", 0x15c2_773e_e4c7_2bf1),
    ("mixed-s2026-i0", 0x5f04_fa8f_1e72_846b),
    ("traffic-city-s2026-i0", 0x707e_7b48_b027_719a),
    ("traffic-open-s2026-i0", 0x4d15_7946_2183_8216),
    ("traffic-platoon-s2026-i0", 0x62b0_57e1_afe8_8617),
    ("swarm-city-s2026-i0", 0xd61f_601e_71f9_6ef4),
    ("swarm-terrain-s2026-i0", 0x130f_5fab_4e4b_1a88),
    ("city-s2026-i1", 0x79e0_6d42_e666_aae9),
    ("forest-s2026-i1", 0xf4c2_e072_6c7c_c1d7),
    ("terrain-s2026-i1", 0x7bff_c38f_c163_b56a),
    ("trap-s2026-i1", 0x21c2_bc13_34a7_1703),
    ("mixed-s2026-i1", 0xef88_3ee3_74ba_8eeb),
    ("traffic-city-s2026-i1", 0x5209_e3d0_9320_afc8),
    ("traffic-open-s2026-i1", 0xea5e_a7d7_e0ff_a391),
    ("traffic-platoon-s2026-i1", 0x01ce_95c1_081a_4c2e),
    ("swarm-city-s2026-i1", 0x66b1_7f8c_863a_6fbd),
    ("swarm-terrain-s2026-i1", 0x6eaa_acee_bf16_507f),
    ("city-s2026-i2", 0x09ed_4ea8_16a6_ee93),
    ("forest-s2026-i2", 0x0a11_aab5_2432_c988),
    ("terrain-s2026-i2", 0x075c_f249_04d1_b0a0),
    ("trap-s2026-i2", 0x2274_9c7b_110b_80c6),
    ("mixed-s2026-i2", 0xb8b3_b7a1_9b19_019b),
    ("traffic-city-s2026-i2", 0xeeeb_c6d2_0a02_456e),
    ("traffic-open-s2026-i2", 0x26d0_b689_0b3b_8933),
    ("traffic-platoon-s2026-i2", 0x14c1_c27d_ec92_dc8b),
    ("swarm-city-s2026-i2", 0x7ac0_a87a_df08_0485),
    ("swarm-terrain-s2026-i2", 0xb71d_4a0a_a7f6_df6e),
    ("city-s2026-i3", 0xd8a0_1a01_3fcd_b3db),
    ("forest-s2026-i3", 0xb230_8138_4d08_c8e1),
    ("terrain-s2026-i3", 0xb25f_576a_fba0_ffde),
    ("trap-s2026-i3", 0x948b_bba8_e17f_a3d3),
    ("mixed-s2026-i3", 0xdb6e_31dc_5ffa_3b63),
    ("traffic-city-s2026-i3", 0xec76_6d56_c778_7ed0),
    ("traffic-open-s2026-i3", 0x5d6f_3f6a_73c1_9787),
    ("traffic-platoon-s2026-i3", 0x590d_3e0f_ad75_8245),
    ("swarm-city-s2026-i3", 0x2913_684b_48d4_e9ad),
    ("swarm-terrain-s2026-i3", 0xb7c7_26b8_db6f_5ede),
];

#[test]
fn the_default_options_give_the_bytes_of_the_generators_before_options() {
    let now = all();
    assert_eq!(now.len(), PINNED.len());
    for ((name, hash), (pinned_name, pinned)) in now.iter().zip(PINNED) {
        assert_eq!(name, pinned_name);
        assert_eq!(*hash, pinned, "{name}: other bytes than before options");
    }
}
