//! Any text as a sweep, TOML and JSON: a valid sweep whose points build and which ships
//! as JSON and back unchanged, or a short error; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use quadgait_fuzz::check_message;
use quadgait_sweep::Sweep;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for parsed in [Sweep::from_toml_str(text), Sweep::from_json_str(text)] {
        match parsed {
            Ok(s) => {
                s.validate().unwrap();
                assert!(s.tasks().len() >= s.num_points());
                for p in 0..s.num_points().min(4) {
                    s.point(p).unwrap();
                }
                assert_eq!(Sweep::from_json_str(&s.to_json_string()).unwrap(), s);
            }
            Err(e) => check_message(&e.to_string(), text),
        }
    }
});
