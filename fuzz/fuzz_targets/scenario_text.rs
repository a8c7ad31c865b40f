//! Any text as a scenario, TOML and JSON: a plan whose first steps stay finite or halt,
//! or a short error; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use quadgait_fuzz::{check_message, check_steps};
use quadgait_scenario::Plan;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for parsed in [Plan::from_toml_str(text), Plan::from_json_str(text)] {
        match parsed {
            Ok(plan) => {
                let mut d = *plan.initial_state();
                let profile = &plan.scenario().speed;
                let n = plan.steps().min(300) as usize;
                check_steps(plan.model(), &mut d, n, |t| profile.at(t));
            }
            Err(e) => check_message(&e.to_string(), text),
        }
    }
});
