//! Holdfast's latency benchmarker. Every figure is printed next to a reference measured in the
//! same run where one exists (cyclictest for loops, UDP/TCP loopback for IPC), and can be
//! written to JSON.

pub mod campaign_cost;
pub mod cli;
pub mod controller_cost;
pub mod external_latency;
pub mod ipc_latency;
pub mod jitter;
pub mod live;
pub mod plant_cost;
pub mod recorder_cost;
pub mod report;

/// CPU cores on this machine.
pub fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}
