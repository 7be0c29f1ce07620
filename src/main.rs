//! The `depsim` binary: MPI set-up around [`depsim::cli::main`].

use std::process::ExitCode;

fn main() -> ExitCode {
    let env = match decomposition::Environment::init() {
        Ok(env) => env,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(depsim::cli::EXIT_FAILED);
        }
    };
    let code = depsim::cli::main(&env, std::env::args_os());
    // Finalise MPI before exiting.
    drop(env);
    ExitCode::from(code)
}
