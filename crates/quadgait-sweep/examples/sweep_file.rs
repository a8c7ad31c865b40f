//! Runs a sweep file and writes its outputs: `cargo run --release -p quadgait-sweep
//! --example sweep_file -- SWEEP.toml OUT_DIR`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sweep = quadgait_sweep::Sweep::from_path(std::path::Path::new(&args[0]))?;
    let t = std::time::Instant::now();
    let r = quadgait_sweep::run(&sweep, 0, || {})?;
    println!(
        "{} tasks in {:.2} s",
        sweep.tasks().len(),
        t.elapsed().as_secs_f64()
    );
    for p in r.write_to(std::path::Path::new(&args[1]))? {
        println!("{}", p.display());
    }
    Ok(())
}
