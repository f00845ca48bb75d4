use std::process::ExitCode;

use clap::Parser;
use fixed_rate::alloc_counter::CountingAllocator;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[derive(Parser)]
#[command(name = "bench", about = "Holdfast latency benchmarker")]
struct Cli {
    #[command(flatten)]
    args: bench::cli::BenchArgs,
}

fn main() -> ExitCode {
    match bench::cli::run(Cli::parse().args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
