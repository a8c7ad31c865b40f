//! Puts the board's memory.x where cortex-m-rt's link.x finds it, and links with link.x,
//! for the bare-metal targets only (the host build is the reference run, a normal binary).
//!
//! thumbv7m-none-eabi is the LM3S6965 (Cortex-M3); thumbv7em-none-eabihf is an MPS2 board
//! (AN500, Cortex-M7, or AN386, Cortex-M4F: the same memory map, the CPU chosen with
//! `-C target-cpu`, see .cargo/config.toml).
use std::{env, fs, path::PathBuf};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=memory");
    let target = env::var("TARGET").unwrap();
    let memory = match target.as_str() {
        "thumbv7m-none-eabi" => "memory/lm3s6965evb.x",
        "thumbv7em-none-eabihf" | "thumbv7em-none-eabi" => "memory/mps2.x",
        t if t.ends_with("-none-eabi") || t.ends_with("-none-eabihf") => {
            panic!("quadgait-firmware: no memory map for {t} (see build.rs)")
        }
        _ => return,
    };
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    fs::copy(memory, out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
