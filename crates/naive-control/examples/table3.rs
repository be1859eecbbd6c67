//! Only the disturbance and command part of `reproduce`: Table 3 and Figs. 11–14 into a folder.
//!
//! `cargo run --release -p naive-control --example table3 [out-dir]`

use naive_control::report::table3::ResponseSection;
use naive_control::report::{ReproduceOptions, Section};
use std::time::Instant;

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "report".into());
    // A section writes straight into its folder, which must exist.
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("error: cannot create {out}: {e}");
        std::process::exit(1);
    }
    // Table 3 names no tuned NAST; the command words are the command line's.
    let options = ReproduceOptions::new(out, "naive-control reproduce", |result| {
        format!("naive-control nominal --controllers {}", result.id)
    });
    let start = Instant::now();
    match ResponseSection.write(&options, &|| {}) {
        Ok(summary) => {
            println!("{}", summary.display.unwrap_or_default());
            eprintln!(
                "{} in {:.1} s",
                summary.summary,
                start.elapsed().as_secs_f64()
            );
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
