//! The `adof` command: parses the command line and hands over to [`adof::cli`].

fn main() -> std::process::ExitCode {
    adof::cli::run()
}
