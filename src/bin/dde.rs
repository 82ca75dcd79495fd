//! The `dde` command line; see `torsional_dr::cli`.

fn main() -> std::process::ExitCode {
    torsional_dr::cli::main()
}
