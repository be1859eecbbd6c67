//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

fn main() -> std::process::ExitCode {
    naive_control_cli::CommandLine::new().run()
}
