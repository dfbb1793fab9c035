//! Malformed scenario and suite files give errors that name the file, the
//! line and the field, and say what is allowed. The expected line is found
//! by searching the fixture's text, so the tests follow the fixtures.

use std::path::PathBuf;
use trafficloop_scenarios::{ScenarioError, load_scenario, load_suite};

fn bad(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/bad")
        .join(name)
}

/// 1-based line of the `nth` (0-based) line containing `needle`.
fn line_with(path: &PathBuf, needle: &str, nth: usize) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.contains(needle))
        .nth(nth)
        .unwrap_or_else(|| panic!("`{needle}` not in {}", path.display()))
        .0
        + 1
}

fn assert_error(err: ScenarioError, path: &PathBuf, field: &str, line: usize, says: &[&str]) {
    let shown = err.to_string();
    assert_eq!(err.file, *path, "{shown}");
    assert_eq!(err.field, field, "{shown}");
    assert_eq!(err.line, Some(line), "{shown}");
    let head = format!("{}:{line}: field `{field}`: ", path.display());
    assert!(
        shown.starts_with(&head),
        "`{shown}` should start with `{head}`"
    );
    for s in says {
        assert!(shown.contains(s), "`{shown}` should say `{s}`");
    }
}

fn scenario_error(name: &str) -> (ScenarioError, PathBuf) {
    let p = bad(name);
    (load_scenario(&p).expect_err("the fixture is malformed"), p)
}

#[test]
fn missing_field() {
    let (e, p) = scenario_error("missing_field.toml");
    assert_error(e, &p, "duration_s", 1, &["required"]);
}

#[test]
fn unknown_field_lists_the_allowed_ones() {
    let (e, p) = scenario_error("unknown_field.toml");
    let line = line_with(&p, "per_hourr", 0);
    assert_error(
        e,
        &p,
        "demand.per_hourr",
        line,
        &["not allowed", "default_per_hour", "flows"],
    );
}

#[test]
fn wrong_type() {
    let (e, p) = scenario_error("wrong_type.toml");
    let line = line_with(&p, "duration_s", 0);
    assert_error(e, &p, "duration_s", line, &["invalid type", "string"]);
}

#[test]
fn wrong_type_inside_map_parameters() {
    let (e, p) = scenario_error("wrong_param_type.toml");
    let line = line_with(&p, "signalised", 0);
    assert_error(e, &p, "map.signalised", line, &["boolean"]);
}

#[test]
fn negative_flow() {
    let (e, p) = scenario_error("negative_flow.toml");
    let line = line_with(&p, "per_hour = -5", 0);
    assert_error(
        e,
        &p,
        "demand.flows[1].per_hour",
        line,
        &["must be >= 0", "got -5"],
    );
}

#[test]
fn unknown_generator_lists_the_known_ones() {
    let (e, p) = scenario_error("unknown_generator.toml");
    let line = line_with(&p, "generator =", 0);
    assert_error(
        e,
        &p,
        "map.generator",
        line,
        &["spaghetti_junction", "roundabout", "town_grid", "custom"],
    );
}

#[test]
fn disconnected_custom_map_names_the_lane() {
    let (e, p) = scenario_error("disconnected_custom.toml");
    let line = line_with(&p, "[[map.lanes]]", 1);
    assert_error(e, &p, "map.lanes[1]", line, &["lane 1", "not reachable"]);
}

#[test]
fn generator_parameter_out_of_range() {
    let (e, p) = scenario_error("bad_map_param.toml");
    let line = line_with(&p, "arms", 0);
    assert_error(e, &p, "map.arms", line, &["between 3 and 5", "got 7"]);
}

#[test]
fn unknown_entry_lists_the_map_entries() {
    let (e, p) = scenario_error("unknown_entry.toml");
    let line = line_with(&p, "entry = \"north\"", 0);
    assert_error(
        e,
        &p,
        "demand.flows[0].entry",
        line,
        &["north", "east", "west", "south"],
    );
}

#[test]
fn dt_must_be_a_tenth() {
    let (e, p) = scenario_error("bad_dt.toml");
    let line = line_with(&p, "dt =", 0);
    assert_error(e, &p, "dt", line, &["0.1", "0.05"]);
}

#[test]
fn inline_suite_scenario_errors_carry_their_path() {
    let p = bad("bad_suite.toml");
    let e = load_suite(&p).expect_err("the second inline scenario is malformed");
    let line = line_with(&p, "lanes = 1", 0);
    assert_error(e, &p, "scenarios[1].map.lanes", line, &["between 2 and 5"]);
}

#[test]
fn missing_scenario_file_in_a_suite() {
    let p = bad("missing_file_suite.toml");
    let e = load_suite(&p).expect_err("nowhere.toml does not exist");
    let line = line_with(&p, "nowhere.toml", 0);
    assert_error(
        e,
        &p,
        "scenario_files[1]",
        line,
        &["does not exist", "relative to the suite"],
    );
}

#[test]
fn syntax_error_has_a_line() {
    let dir = std::env::temp_dir().join(format!("trafficloop-scen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("syntax.toml");
    std::fs::write(
        &p,
        "name = \"x\"\nduration_s = 30\n[map\ngenerator = \"road\"\n",
    )
    .unwrap();
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.line, Some(3), "{e}");
    assert!(e.to_string().contains("not valid TOML"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unreadable_file_names_the_file() {
    let p = bad("does_not_exist.toml");
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.file, p);
    assert!(e.to_string().contains("cannot read"), "{e}");
}

#[test]
fn driver_range_of_the_wrong_shape_says_what_is_allowed() {
    let (e, p) = scenario_error("bad_range.toml");
    let line = line_with(&p, "time_headway", 0);
    assert_error(
        e,
        &p,
        "drivers.time_headway",
        line,
        &["a number or a [lo, hi] pair"],
    );
}

#[test]
fn a_map_without_entries_is_refused_instead_of_running_empty() {
    let (e, p) = scenario_error("no_entries_custom.toml");
    let line = line_with(&p, "[map]", 0);
    assert_error(e, &p, "map", line, &["has no entries", "[[map.entries]]"]);
}

#[test]
fn a_missing_field_is_named_even_when_its_table_starts_with_another_key() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.toml");
    std::fs::write(&p, "name = \"no_duration\"\n[map]\ngenerator = \"road\"\n").unwrap();
    let e = load_scenario(&p).unwrap_err();
    assert_eq!(e.field, "duration_s", "{e}");
    let suite = dir.path().join("suite.toml");
    std::fs::write(
        &suite,
        "name = \"s\"\n[[scenarios]]\nname = \"x\"\n[scenarios.map]\ngenerator = \"road\"\n",
    )
    .unwrap();
    let e = trafficloop_scenarios::load_suite(&suite).unwrap_err();
    assert_eq!(e.field, "scenarios[0].duration_s", "{e}");
}
