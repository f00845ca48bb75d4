//! The dry run's body: the plant, moved by the PLC emulator's drives and seen by the QTM
//! emulator, so `holdfast basin --dry-run` is closed-loop. The drives' actual rpm and azimuth
//! (the PLC's feedback block) become full-scale thrust through the gateway's own calibration
//! and Froude scale; the plant adds its thrust lag and moves; its full-scale pose becomes the
//! model-scale pose QTM would stream through the gateway's own frame map, inverted. Vessel time
//! runs √λ faster than the wall clock, as in the basin.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::Context;
use hw_gateway::config::GatewayConfig;
use hw_gateway::emulator::plc::PlcState;
use hw_gateway::emulator::qtm::QtmPose;
use hw_gateway::plc::link::PlcScaling;
use hw_gateway::plc::map::{COMMAND_LEN, FEEDBACK_LEN};
use hw_gateway::pose::FrameMap;
use plant_sim::plant::{Plant, PlantFiles};
use shared_types::config::ProcessSetConfig;
use shared_types::froude::{FroudeScale, Quantity};
use shared_types::ThrustCommand;

pub struct PlantBody {
    plant: Plant,
    scaling: PlcScaling,
    map: FrameMap,
    scale: FroudeScale,
    command_start: usize,
    feedback_start: usize,
}

impl PlantBody {
    /// The body of `set` (its vessel, plant file and environment, calm water without one) seen
    /// through `gateway`.
    pub fn new(set: &ProcessSetConfig, gateway: &GatewayConfig) -> anyhow::Result<Self> {
        let plant_file = set.plant_config.as_deref().with_context(|| {
            format!(
                "{}: a dry run needs `plant_config` (the emulated body is the plant)",
                set.source.display()
            )
        })?;
        // The step a twin's plant takes for this set's controller step h.
        let h = set
            .processes
            .iter()
            .find(|p| p.program == shared_types::config::Program::Controller)
            .map(|p| p.controller_step_s())
            .unwrap_or(shared_types::config::DEFAULT_CONTROLLER_STEP_S);
        let files = PlantFiles::load(&set.vessel, plant_file, set.environment.as_deref())?;
        let plant = Plant::new(
            &files.vessel,
            &files.config,
            &files.db,
            &files.environment,
            campaign::runner::plant_steps(h).1,
        )?;
        let scale = FroudeScale::new(gateway.scale.lambda, gateway.scale.gamma)?;
        let scaling = PlcScaling::new(
            scale,
            &files.vessel.thrusters,
            gateway.plc.thruster.clone(),
            gateway.scale.model_water_density_kg_m3,
        )
        .context("plc.thruster")?;
        let map = FrameMap::new(&gateway.basin_frame).context("basin_frame")?;
        Ok(Self {
            plant,
            scaling,
            map,
            scale,
            command_start: gateway.plc.map.command_start as usize,
            feedback_start: gateway.plc.map.feedback_start as usize,
        })
    }

    /// Full-scale thrust the drives give with these PLC registers.
    pub fn thrust(&self, registers: &[u16; 256]) -> ThrustCommand {
        let (c, f) = (self.command_start, self.feedback_start);
        let fb = self.scaling.feedback(
            &registers[f..f + FEEDBACK_LEN as usize],
            &registers[c..c + COMMAND_LEN as usize],
        );
        ThrustCommand {
            thruster_count: fb.thruster_count,
            thrust_n: fb.thrust_n,
            azimuth_rad: fb.azimuth_rad,
            ..Default::default()
        }
    }

    /// One plant step with the drives as the registers say.
    pub fn step(&mut self, registers: &[u16; 256]) {
        let cmd = self.thrust(registers);
        self.plant.command(&cmd);
        self.plant.step();
    }

    pub fn vessel_time_s(&self) -> f64 {
        self.plant.vessel_time_s()
    }

    /// What QTM streams for the body now; None if the plant has gone non-finite (the body is
    /// then reported unseen, and the gateway's loss handling takes over).
    pub fn qtm_pose(&self) -> Option<QtmPose> {
        let eta = self.plant.state().eta;
        let l = self.scale.to_model_scale(Quantity::Length, 1.0);
        let (position_mm, rotation) = self.map.qtm_pose(
            [eta[0] * l, eta[1] * l, eta[2] * l],
            [eta[3], eta[4], eta[5]],
        );
        position_mm
            .iter()
            .chain(&rotation)
            .all(|v| v.is_finite())
            .then_some(QtmPose {
                position_mm,
                rotation,
            })
    }

    /// Wall time that one vessel second takes in the basin (1/√λ).
    fn wall_per_vessel_s(&self) -> f64 {
        1.0 / self.scale.factor(Quantity::Time)
    }
}

/// Steps `body` on the wall clock (vessel time = wall time × √λ since the start) with the
/// drives in `registers`, putting each pose into `pose`, until `stop` is set. The steps keep
/// absolute times, so a late wake-up catches up instead of slowing the body's time.
pub fn drive(
    mut body: PlantBody,
    registers: Arc<Mutex<PlcState>>,
    pose: Arc<Mutex<Option<QtmPose>>>,
    stop: Arc<AtomicBool>,
) {
    let put = |p: Option<QtmPose>| {
        if let Ok(mut slot) = pose.lock() {
            *slot = p;
        }
    };
    put(body.qtm_pose());
    let start = Instant::now();
    let wall_per_vessel_s = body.wall_per_vessel_s();
    while !stop.load(Ordering::Relaxed) {
        let due = start
            + Duration::from_secs_f64(
                (body.vessel_time_s() + body.plant.dt_s()) * wall_per_vessel_s,
            );
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        let Ok(regs) = registers.lock().map(|s| s.registers) else {
            put(None); // the PLC emulator panicked: no drives, no body
            return;
        };
        body.step(&regs);
        put(body.qtm_pose());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hw_gateway::plc::map::{self, feedback, status};

    fn set() -> ProcessSetConfig {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        ProcessSetConfig::load(&root.join("config/sets/basin.toml")).unwrap()
    }

    fn gateway(set: &ProcessSetConfig) -> GatewayConfig {
        GatewayConfig::load(set.gateway_config.as_ref().unwrap()).unwrap()
    }

    #[test]
    fn drives_push_the_body_the_way_the_thrust_points() {
        let set = set();
        let gw = gateway(&set);
        let mut body = PlantBody::new(&set, &gw).unwrap();
        let start = body.qtm_pose().unwrap();
        // T4 (main propeller, thrust ahead) at 1500 model rpm, the rest stopped.
        let mut regs = [0u16; 256];
        let f0 = gw.plc.map.feedback_start as usize;
        regs[f0 + feedback::STATUS] = status::SYS_ENABLED;
        regs[f0 + feedback::FIRST_THRUSTER + 6] = map::encode_rpm(1500.0);
        let cmd = body.thrust(&regs);
        // By hand: K_T ρ n² D⁴ = 0.45 · 1000 · 25² · 0.09⁴ = 1.845 N model, × λ³γ at full scale.
        let expected = 0.45 * 1000.0 * 25.0f64.powi(2) * 0.09f64.powi(4) * 50f64.powi(3) * 1.025;
        assert!(
            (cmd.thrust_n[3] - expected).abs() < 1e-6 * expected,
            "{cmd:?}"
        );
        assert_eq!(cmd.thrust_n[..3], [0.0; 3]);
        let steps = (60.0 / body.plant.dt_s()).round() as usize;
        for _ in 0..steps {
            body.step(&regs);
        }
        let now = body.qtm_pose().unwrap();
        // 60 s of vessel time ahead (basin north is QTM +x): metres at full scale, so tens of
        // mm in the basin; no sideways drift in calm water.
        let dx = now.position_mm[0] - start.position_mm[0];
        let dy = now.position_mm[1] - start.position_mm[1];
        assert!(dx > 20.0, "moved {dx} mm north");
        assert!(dy.abs() < 0.05 * dx, "drifted {dy} mm sideways");
        assert!((body.vessel_time_s() - steps as f64 * body.plant.dt_s()).abs() < 1e-9);
    }
}
