//! The walk-to-trot run of quadgait-core ([`quadgait_firmware::walk_to_trot`]).
//!
//! Built for a thumbv7 target it is a `no_std`, `no_main` firmware for the boards QEMU
//! emulates (build.rs picks the memory map): it prints the run to the semihosting stdout,
//! then its own measurements to the semihosting stderr (instructions per step, the painted
//! stack peak), and exits through semihosting with 0, or 1 if printing failed. Built for
//! the host it is the reference run: the same text on stdout, nothing else.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

#[cfg(not(target_os = "none"))]
fn main() {
    let mut text = String::new();
    quadgait_firmware::walk_to_trot(&mut text, |_| {}).expect("formatting into a String");
    print!("{text}");
}

#[cfg(target_os = "none")]
mod mcu {
    use core::fmt::Write;
    use cortex_m::peripheral::{syst::SystClkSource, SYST};
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use panic_semihosting as _;
    use quadgait_firmware::{walk_to_trot, Mark, TROT_STEPS, WALK_STEPS};

    /// SysTick counts core-clock ticks down from here; a part of the run is timed from a
    /// restart to a read, so it may take up to 2^24 ticks (671 M instructions at QEMU's
    /// 25 MHz MPS2 clock, 1342 M at the LM3S6965's 12.5 MHz) before it overflows.
    const RELOAD: u32 = 0x00ff_ffff;

    /// Restarts SysTick from RELOAD and returns the count it starts from.
    fn restart(syst: &mut SYST) -> u32 {
        syst.clear_current();
        // Writing CVR zeroes it; the counter reloads on the next tick. Wait for that, and
        // clear the COUNTFLAG it may set, so only a real wrap is seen later.
        while SYST::get_current() == 0 {}
        let _ = syst.has_wrapped();
        SYST::get_current()
    }

    /// Ticks since `restart` returned `from`, or None if the counter wrapped.
    fn elapsed(syst: &mut SYST, from: u32) -> Option<u32> {
        let now = SYST::get_current();
        if syst.has_wrapped() {
            None
        } else {
            Some(from - now)
        }
    }

    /// Iterations of the calibration loop: two instructions each (`subs`, `bne`).
    const CALIBRATION_LOOPS: u32 = 1_000_000;

    /// Ticks of `CALIBRATION_LOOPS` turns of a two-instruction loop. Under QEMU's
    /// `-icount shift=0` every instruction advances the virtual clock by 1 ns, so this
    /// converts the board's tick rate (whatever QEMU's clock tree makes it) into
    /// instructions.
    fn calibrate(syst: &mut SYST) -> Option<u32> {
        let from = restart(syst);
        // SAFETY: a register-only countdown loop; touches no memory, no stack.
        unsafe {
            core::arch::asm!(
                "2:",
                "subs {n}, {n}, #1",
                "bne 2b",
                n = inout(reg) CALIBRATION_LOOPS => _,
                options(nomem, nostack),
            );
        }
        elapsed(syst, from)
    }

    /// Bytes of stack used so far: the stack grows down from `_stack_start` to
    /// `_stack_end`, painted 0xcccccccc by cortex-m-rt's reset handler (feature
    /// paint-stack); the lowest word that lost its paint is the high-water mark.
    fn stack_peak() -> u32 {
        extern "C" {
            static _stack_start: u32;
            static _stack_end: u32;
        }
        let top = core::ptr::addr_of!(_stack_start) as usize;
        let mut p = core::ptr::addr_of!(_stack_end) as usize;
        // SAFETY: [_stack_end, _stack_start) is RAM (cortex-m-rt's link.x), word-aligned.
        while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == 0xcccc_cccc {
            p += 4;
        }
        (top - p) as u32
    }

    /// Instructions per step from the ticks of `steps` steps and the calibration's ticks.
    fn per_step(ticks: Option<u32>, calibration: Option<u32>, steps: u32) -> Option<u64> {
        let (t, c) = (u64::from(ticks?), u64::from(calibration?));
        Some(t * 2 * u64::from(CALIBRATION_LOOPS) / c.max(1) / u64::from(steps))
    }

    fn show(out: &mut impl Write, name: &str, value: Option<u64>) {
        let _ = match value {
            Some(v) => write!(out, " {name} {v}"),
            None => write!(out, " {name} overflow"),
        };
    }

    #[entry]
    fn main() -> ! {
        let mut cp = cortex_m::Peripherals::take().unwrap();
        let syst = &mut cp.SYST;
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.enable_counter();

        let calibration = calibrate(syst);
        let mut from = 0;
        let mut ticks = [None; 2];
        let mut out = hio::hstdout().unwrap();
        let printed = walk_to_trot(&mut out, |m| match m {
            Mark::Start => from = restart(syst),
            Mark::WalkDone => {
                ticks[0] = elapsed(syst, from);
                from = restart(syst);
            }
            Mark::TrotDone => ticks[1] = elapsed(syst, from),
        });
        let peak = stack_peak();

        let mut err = hio::hstderr().unwrap();
        let _ = write!(
            err,
            "# calibration ticks for {} instructions:",
            2 * CALIBRATION_LOOPS
        );
        show(&mut err, "", calibration.map(u64::from));
        let _ = write!(err, "\n# instructions per step (under -icount shift=0):");
        show(
            &mut err,
            "walk",
            per_step(ticks[0], calibration, WALK_STEPS),
        );
        show(
            &mut err,
            "trot",
            per_step(ticks[1], calibration, TROT_STEPS),
        );
        let _ = writeln!(err, "\n# stack peak: {} bytes", peak);
        debug::exit(if printed.is_ok() {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        loop {
            cortex_m::asm::bkpt();
        }
    }
}
