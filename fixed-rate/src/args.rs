//! The command-line form of [`LoopOptions`], shared by every process binary. The launcher writes
//! it from a process-set entry with [`LoopArgs::from_process`] and [`LoopArgs::to_args`].

use std::time::Duration;

use clap::Args;
use shared_types::config::{ProcessConfig, Trigger};

use crate::LoopOptions;

#[derive(Debug, Clone, PartialEq, Args)]
pub struct LoopArgs {
    /// Process name (logs, iceoryx2 node name, loop summary).
    #[arg(long)]
    pub name: Option<String>,
    /// Wall-clock loop rate (Hz).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Pin to this CPU core.
    #[arg(long)]
    pub core: Option<usize>,
    /// SCHED_FIFO priority (1..=99); omitted = SCHED_OTHER.
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=99))]
    pub priority: Option<i32>,
    /// Sleep until this many µs before each deadline, then spin.
    #[arg(long, default_value_t = 0)]
    pub spin_margin_us: u64,
    /// mlockall at start-up.
    #[arg(long)]
    pub lock_memory: bool,
    /// Hold /dev/cpu_dma_latency at 0.
    #[arg(long)]
    pub cpu_dma_latency: bool,
    /// What starts a cycle: the clock, or the loop's input (`state`: controllers) with a backup
    /// deadline at 1.5 periods.
    #[arg(long, value_parser = parse_trigger, default_value = "clock")]
    pub trigger: Trigger,
}

fn parse_trigger(s: &str) -> Result<Trigger, String> {
    match s {
        "clock" => Ok(Trigger::Clock),
        "state" => Ok(Trigger::State),
        _ => Err(format!("expected `clock` or `state`, got `{s}`")),
    }
}

/// Loop arguments that cannot make a loop.
#[derive(Debug, thiserror::Error)]
pub enum LoopArgsError {
    #[error("--rate-hz must be within (0, {max}], got {0}", max = shared_types::config::MAX_RATE_HZ)]
    Rate(f64),
}

impl LoopArgs {
    pub fn from_process(p: &ProcessConfig) -> Self {
        Self {
            name: Some(p.name.clone()),
            rate_hz: Some(p.rate_hz),
            core: p.core,
            priority: p.priority,
            spin_margin_us: p.spin_margin_us,
            lock_memory: p.lock_memory,
            cpu_dma_latency: p.cpu_dma_latency,
            trigger: p.trigger,
        }
    }

    pub fn to_args(&self) -> Vec<String> {
        let mut a = Vec::new();
        if let Some(n) = &self.name {
            a.extend(["--name".into(), n.clone()]);
        }
        if let Some(r) = self.rate_hz {
            a.extend(["--rate-hz".into(), r.to_string()]);
        }
        if let Some(c) = self.core {
            a.extend(["--core".into(), c.to_string()]);
        }
        if let Some(p) = self.priority {
            a.extend(["--priority".into(), p.to_string()]);
        }
        a.extend(["--spin-margin-us".into(), self.spin_margin_us.to_string()]);
        if self.lock_memory {
            a.push("--lock-memory".into());
        }
        if self.cpu_dma_latency {
            a.push("--cpu-dma-latency".into());
        }
        if self.trigger != Trigger::Clock {
            a.extend(["--trigger".into(), self.trigger.name().into()]);
        }
        a
    }

    /// Options for a loop named `default_name` running at `default_rate_hz` unless overridden.
    pub fn options(
        &self,
        default_name: &str,
        default_rate_hz: f64,
    ) -> Result<LoopOptions, LoopArgsError> {
        let rate = self.rate_hz.unwrap_or(default_rate_hz);
        if !(rate.is_finite() && rate > 0.0 && rate <= shared_types::config::MAX_RATE_HZ) {
            return Err(LoopArgsError::Rate(rate));
        }
        Ok(LoopOptions {
            name: self
                .name
                .clone()
                .unwrap_or_else(|| default_name.to_string()),
            period: Duration::from_secs_f64(1.0 / rate),
            spin_margin: Duration::from_micros(self.spin_margin_us),
            core: self.core,
            priority: self.priority,
            lock_memory: self.lock_memory,
            cpu_dma_latency: self.cpu_dma_latency,
            trigger: self.trigger,
            stop: crate::StopToken::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        l: LoopArgs,
    }

    #[test]
    fn round_trips_through_the_command_line() {
        let a = LoopArgs {
            name: Some("controller".into()),
            rate_hz: Some(70.7),
            core: Some(1),
            priority: Some(80),
            spin_margin_us: 50,
            lock_memory: true,
            cpu_dma_latency: false,
            trigger: Trigger::State,
        };
        let mut argv = vec!["x".to_string()];
        argv.extend(a.to_args());
        let parsed = Cli::parse_from(argv).l;
        assert_eq!(parsed, a);
        let o = parsed.options("d", 10.0).unwrap();
        assert_eq!(o.name, "controller");
        assert!((o.period.as_secs_f64() - 1.0 / 70.7).abs() < 1e-9);
        assert!(Cli::try_parse_from(["x", "--priority", "120"]).is_err());
        assert!(LoopArgs {
            rate_hz: Some(-1.0),
            ..a
        }
        .options("d", 1.0)
        .is_err());
    }
}
