//! A state from JSON: the bytes themselves, and a real state's JSON with leaves the
//! bytes pick made extreme or of another type. Formatting never panics; a state is
//! refused naming its field, or steps finitely or halts; stepping even a refused state
//! does not panic.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use quadgait_core::{step, Data, Model, Params, MAX_STEPS};
use quadgait_fuzz::{check_message, check_steps, value};
use serde_json::Value;
use std::sync::OnceLock;

fn model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| Model::new(Params::default()).unwrap())
}

fn check(text: &str, v: f64) {
    let model = model();
    let Ok(mut d) = serde_json::from_str::<Data>(text) else {
        return;
    };
    let _ = format!("{d:?}");
    if let Some(h) = d.halted {
        let _ = h.to_string();
    }
    match d.validate(model) {
        Ok(()) => {
            assert!(d.steps <= MAX_STEPS);
            assert!(d.halted.and_then(|h| h.leg()).is_none_or(|l| l < 4));
            check_steps(model, &mut d, 100, |_| v);
        }
        Err(e) => {
            check_message(&e.to_string(), "");
            if d.steps > MAX_STEPS {
                assert_eq!(e.field, "steps");
            }
            for _ in 0..5 {
                if let Err(e) = step(model, &mut d, v) {
                    let _ = e.to_string();
                    break;
                }
            }
        }
    }
}

fn leaves(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                path.push(Value::String(k.clone()));
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Value::from(i));
                leaves(x, path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

fn tampered(u: &mut Unstructured) -> Result<(String, f64)> {
    let model = model();
    let gait = u.int_in_range(0..=2usize)?;
    let mut d = Data::new(model, gait, 1.0 + 3.0 * gait as f64).unwrap();
    for _ in 0..u.int_in_range(0..=600u16)? {
        if step(model, &mut d, 1.0 + 3.0 * gait as f64).is_err() {
            break;
        }
    }
    let mut doc = serde_json::to_value(d).unwrap();
    let mut all = Vec::new();
    leaves(&doc, &mut Vec::new(), &mut all);
    for _ in 0..u.int_in_range(1..=4u8)? {
        let path = &all[u.choose_index(all.len())?];
        let leaf = path.iter().fold(&mut doc, |v, k| match k {
            Value::String(s) => &mut v[s.as_str()],
            _ => &mut v[k.as_u64().unwrap() as usize],
        });
        *leaf = match u.int_in_range(0..=6u8)? {
            0 => Value::Null,
            1 => Value::from(u.arbitrary::<u64>()?),
            2 => Value::from(u.arbitrary::<i64>()?),
            3 => Value::Bool(u.arbitrary()?),
            _ => {
                let x = value(u, leaf.as_f64().unwrap_or(1.0))?;
                serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
            }
        };
    }
    match u.int_in_range(0..=4u8)? {
        0 => doc["halted"] = serde_json::json!({ "hip_on_ground": u.arbitrary::<u8>()? }),
        1 => doc["controller"]["gait"] = Value::from(u.arbitrary::<u16>()?),
        2 => doc["steps"] = Value::from(u.arbitrary::<u64>()?),
        _ => {}
    }
    Ok((doc.to_string(), value(u, 3.0)?))
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        check(text, 1.0);
    }
    if let Ok((text, v)) = tampered(&mut Unstructured::new(data)) {
        check(&text, v);
    }
});
