//! The `streak` command line; it lives in the library as `streak::cli`.

fn main() -> std::process::ExitCode {
    streak::cli::main()
}
