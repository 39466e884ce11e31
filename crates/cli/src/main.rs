//! `pfric`: piston-skirt friction from a case file.

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use pfric_cli::cmd::{calibrate, cycle, film, oil, report, sweep};
use pfric_cli::{Exit, EXIT_ERROR};

#[derive(Parser, Debug)]
#[command(
    name = "pfric",
    version,
    about = "Piston-skirt friction over an engine cycle",
    after_help = "Exit codes: 0 success; 1 a sweep finished but some of its runs failed (their errors are in \
                  sweep.csv; `pfric sweep --allow-failed-runs` exits 0); 2 an error (bad input or arguments, a failed \
                  cycle, a file that cannot be read or written, a refused or locked output folder)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate the piston skirt over engine cycles until periodic.
    Cycle(cycle::CycleArgs),
    /// Print the reference of engine case keys (docs/case-reference.md).
    CaseReference,
    /// Solve one lubricating film (Reynolds equation) from a film file.
    Film(film::FilmArgs),
    /// Print the reference of film file keys (docs/film-file.md).
    FilmReference,
    /// Lubricant library: list oils, evaluate viscosity, plot it.
    Oil(oil::OilArgs),
    /// Run a grid of cases across cores (docs/sweep.md); `sweep merge` joins shards.
    Sweep(sweep::SweepArgs),
    /// Tables and pictures of the validation report from sweep outputs (docs/validation.md).
    Report(report::ReportArgs),
    /// Fit case keys to measurements through the sweep runner (docs/calibrate.md).
    Calibrate(calibrate::CalibrateArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let result = match &cli.command {
        Command::Cycle(args) => cycle::run_cycle(args, &mut out),
        Command::CaseReference => cycle::print_reference(&mut out),
        Command::Film(args) => film::run(args, &mut out),
        Command::FilmReference => film::print_reference(&mut out),
        Command::Oil(args) => oil::run(args, &mut out),
        Command::Sweep(args) => sweep::run(args, &mut out),
        Command::Report(args) => report::run(args, &mut out),
        Command::Calibrate(args) => calibrate::run(args, &mut out),
    };
    let _ = out.flush();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.downcast_ref::<Exit>() {
            Some(exit) => {
                eprintln!("pfric: {}", exit.message);
                ExitCode::from(exit.code)
            }
            None => {
                eprintln!("error: {e:#}");
                ExitCode::from(EXIT_ERROR)
            }
        },
    }
}
