//! The `homing` binary: everything it does is in `homing-commands`.

fn main() -> std::process::ExitCode {
    homing_commands::main()
}
