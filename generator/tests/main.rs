//! The generator's integration tests, one test binary (one link of the crate) with a module
//! per topic. Every `tests/*.rs` file must be declared here: the test
//! `every_test_file_is_a_module` fails on a file that is not.

mod common;

mod architecture;
mod assess_check;
mod bounded_inputs;
mod campaign_e2e;
mod campaign_integrity;
mod cli_grammar;
mod contact_basic;
mod contact_forces;
mod contact_geometry;
mod contact_profiles;
mod contact_tables;
mod deck_rail_level;
mod docs_refs;
mod fem_bridge;
mod fem_modes_cli;
mod foundations_bridge;
mod foundations_cli;
mod foundations_records;
mod foundations_spectra;
mod foundations_suite;
mod listen_gateway;
mod mseed_records;
mod sensitivity_cli;
mod si_definitions;
mod vbi_coupled;
mod vehicle_energy;
mod vehicle_equilibrium;
mod vehicle_lanes;
mod vehicle_lift;
mod vehicle_modes;
mod vehicle_outcome;
mod vehicle_stability;
mod vehicle_statics;
mod vehicle_sweep;

#[test]
fn every_test_file_is_a_module() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let main = std::fs::read_to_string(dir.join("main.rs")).unwrap();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if let Some(stem) = name.strip_suffix(".rs") {
            if stem != "main" && !main.contains(&format!("\nmod {stem};\n")) {
                missing.push(name);
            }
        }
    }
    assert!(
        missing.is_empty(),
        "test files not declared in tests/main.rs: {missing:?}"
    );
}
