//! The `depsim` binary: MPI set-up around [`depsim::app::cli::main`].

use std::process::ExitCode;

fn main() -> ExitCode {
    let env = match decomposition::Environment::init() {
        Ok(env) => env,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(depsim::app::cli::EXIT_FAILED);
        }
    };
    let code = depsim::app::cli::main(&env, std::env::args_os());
    // Finalise MPI before exiting.
    drop(env);
    ExitCode::from(code)
}
