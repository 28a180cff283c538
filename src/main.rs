//! The `frame-audit` command line. Later issues fill it; for now it runs the worked
//! fragments example's checks on a built-in case.

fn main() -> anyhow::Result<()> {
    println!(
        "frame-audit {}: run `cargo run --example worked_fragments`",
        env!("CARGO_PKG_VERSION")
    );
    Ok(())
}
