//! The one-QP-per-cycle allocator (Johansen et al. 2004) on clarabel, with one persistent solver
//! whose data (never its sparsity pattern) is updated each cycle.
//!
//! Variables x = [Δu (m), Δα (rotatable only), s (3) | t (m, power cone only)], in kN and rad:
//!
//!   min  Σ W_i p_i(Δu_i) + Δαᵀ Ω Δα + sᵀ Q s + g_ρᵀ Δα
//!   s.t. s + B(α₀) Δu + ∂(B(α) ũ₀)/∂α|α₀ Δα = τ − B(α₀) u₀
//!        Δu_min ≤ Δu ≤ Δu_max,  Δα_min ≤ Δα ≤ Δα_max   (magnitude, rate, angle, slew)
//!
//! p_i is the Taylor model of |u|^{3/2} about u₀ (gradient 1.5√|u₀|, curvature 0.75/√|u₀|
//! with a floor), or, in the power-cone formulation, p_i = t_i with (t_i, 1, u₀+Δu_i) in the
//! 3-D power cone K(2/3), i.e. t_i ≥ |u_i|^{3/2} exactly. g_ρ is the gradient of the
//! singularity term ρ / (ε + det(B Bᵀ)) at α₀. ũ₀ is u₀ with its magnitude raised to the floor,
//! so that an idle azimuth still sees what turning would bring (the zero-thrust trap).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use shared_types::MAX_THRUSTERS;

use super::{
    moment_scale_m, Actuation, AllocationSettings, AllocationSetupError, StepBounds,
    ThrusterGeometry, FORCE_SCALE_N,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    TaylorQp,
    PowerCone,
}

/// Smallest thrust magnitude the Taylor model and the azimuth Jacobian use, as a fraction of
/// the thruster's maximum.
const THRUST_FLOOR_FRACTION: f64 = 0.01;
/// Constraint violation (scaled units: kN, rad) up to which an early-stopped solution is used.
const ACCEPT_TOLERANCE: f64 = 1e-3;
/// Iteration budget of one solve. There is deliberately no wall-clock limit: a solve's result
/// must not depend on how busy the machine is (campaigns replay bit for bit); in the real-time
/// loop an overrun shows as a counted deadline miss instead.
const MAX_ITERATIONS: u32 = 50;

pub enum QpResult {
    Solved {
        next: Actuation,
        iterations: u32,
        slack: [f64; 3],
    },
    Inexact {
        next: Actuation,
        iterations: u32,
        slack: [f64; 3],
    },
    Unusable {
        iterations: u32,
    },
}

pub struct QpAllocator {
    data: QpData,
    solver: DefaultSolver<f64>,
}

/// The problem data, rewritten each cycle in the order of the fixed sparsity pattern.
struct QpData {
    formulation: Formulation,
    m: usize,
    /// Thruster index of each Δα variable.
    az_thruster: Vec<usize>,
    length_m: f64,
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl QpAllocator {
    pub fn new(
        thrusters: &[ThrusterGeometry],
        formulation: Formulation,
    ) -> Result<Self, AllocationSetupError> {
        let m = thrusters.len();
        let az_thruster: Vec<usize> = (0..m).filter(|&i| thrusters[i].rotatable).collect();
        let na = az_thruster.len();
        let cone = formulation == Formulation::PowerCone;
        let n = m + na + 3 + if cone { m } else { 0 };
        let cone_base = 3 + 2 * (m + na);
        let rows = cone_base + if cone { 3 * m } else { 0 };

        // Sparsity pattern, column by column, rows ascending.
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        for i in 0..m {
            rowval.extend([0, 1, 2, 3 + 2 * i, 4 + 2 * i]);
            if cone {
                rowval.push(cone_base + 3 * i + 2);
            }
            colptr.push(rowval.len());
        }
        for j in 0..na {
            rowval.extend([0, 1, 2, 3 + 2 * (m + j), 4 + 2 * (m + j)]);
            colptr.push(rowval.len());
        }
        for k in 0..3 {
            rowval.push(k);
            colptr.push(rowval.len());
        }
        if cone {
            for i in 0..m {
                rowval.push(cone_base + 3 * i);
                colptr.push(rowval.len());
            }
        }
        let nnz = rowval.len();
        let mut data = QpData {
            formulation,
            m,
            az_thruster,
            length_m: moment_scale_m(thrusters),
            p: vec![0.0; n],
            q: vec![0.0; n],
            a: vec![0.0; nnz],
            b: vec![0.0; rows],
        };
        let idle = Actuation::idle(thrusters);
        let settings = AllocationSettings::defaults(thrusters);
        let bounds = StepBounds::new(thrusters, &settings, &idle, 0.1);
        data.fill(thrusters, [0.0; 3], &idle, &bounds, &settings);

        let a_mat = CscMatrix::new(rows, n, colptr, rowval, data.a.clone());
        let p_mat = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), data.p.clone());
        let mut cones = vec![
            SupportedConeT::ZeroConeT(3),
            SupportedConeT::NonnegativeConeT(2 * (m + na)),
        ];
        if cone {
            cones.extend((0..m).map(|_| SupportedConeT::PowerConeT(2.0 / 3.0)));
        }
        let solver =
            DefaultSolver::new(&p_mat, &data.q, &a_mat, &data.b, &cones, solver_settings())
                .map_err(|e| AllocationSetupError::Solver(format!("{e:?}")))?;
        if !solver.is_data_update_allowed() {
            return Err(AllocationSetupError::Solver(
                "data updates not allowed".into(),
            ));
        }
        Ok(Self { data, solver })
    }

    /// One allocation from `prev` toward `tau` (SI).
    pub fn solve(
        &mut self,
        thrusters: &[ThrusterGeometry],
        tau: [f64; 3],
        prev: &Actuation,
        bounds: &StepBounds,
        settings: &AllocationSettings,
    ) -> QpResult {
        let d = &mut self.data;
        d.fill(thrusters, tau, prev, bounds, settings);
        let updated = self
            .solver
            .update_P(&d.p)
            .and_then(|_| self.solver.update_q(&d.q))
            .and_then(|_| self.solver.update_A(&d.a))
            .and_then(|_| self.solver.update_b(&d.b));
        if updated.is_err() {
            return QpResult::Unusable { iterations: 0 };
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        let iterations = sol.iterations;
        let x = &sol.x;
        if !x.iter().all(|v| v.is_finite()) {
            return QpResult::Unusable { iterations };
        }
        let (m, na, f) = (d.m, d.na(), FORCE_SCALE_N);
        let mut next = *prev;
        let mut violation: f64 = 0.0;
        for i in 0..m {
            let du = x[i] * f;
            violation = violation
                .max((bounds.du_min[i] - du) / f)
                .max((du - bounds.du_max[i]) / f);
            next.thrust_n[i] = prev.thrust_n[i] + du.clamp(bounds.du_min[i], bounds.du_max[i]);
        }
        for (j, &i) in d.az_thruster.iter().enumerate() {
            let da = x[m + j];
            violation = violation
                .max(bounds.da_min[i] - da)
                .max(da - bounds.da_max[i]);
            next.azimuth_rad[i] = thrusters[i].normalise_azimuth(
                prev.azimuth_rad[i] + da.clamp(bounds.da_min[i], bounds.da_max[i]),
            );
        }
        let slack = [
            x[m + na] * f,
            x[m + na + 1] * f,
            x[m + na + 2] * f * d.length_m,
        ];
        // The equality residual, recomputed from the solution itself.
        let mut residual: f64 = 0.0;
        for k in 0..3 {
            let mut lhs = x[m + na + k];
            for i in 0..m {
                lhs += d.a[d.du_column(i) + k] * x[i];
            }
            for j in 0..na {
                lhs += d.a[d.da_column(j) + k] * x[m + j];
            }
            residual = residual.max((lhs - d.b[k]).abs());
        }
        match sol.status {
            SolverStatus::Solved => QpResult::Solved {
                next,
                iterations,
                slack,
            },
            _ if violation <= ACCEPT_TOLERANCE && residual <= ACCEPT_TOLERANCE => {
                QpResult::Inexact {
                    next,
                    iterations,
                    slack,
                }
            }
            _ => QpResult::Unusable { iterations },
        }
    }
}

impl QpData {
    fn na(&self) -> usize {
        self.az_thruster.len()
    }

    /// Offset in `a` of the first (row 0) entry of thruster i's Δu column.
    fn du_column(&self, i: usize) -> usize {
        i * if self.formulation == Formulation::PowerCone {
            6
        } else {
            5
        }
    }

    /// Offset in `a` of the first entry of the j-th Δα column.
    fn da_column(&self, j: usize) -> usize {
        self.du_column(self.m) + 5 * j
    }

    /// Writes P, q, A and b for this cycle, in the order of the sparsity pattern.
    fn fill(
        &mut self,
        thrusters: &[ThrusterGeometry],
        tau: [f64; 3],
        prev: &Actuation,
        bounds: &StepBounds,
        s: &AllocationSettings,
    ) {
        let (m, na, l) = (self.m, self.na(), self.length_m);
        let cone = self.formulation == Formulation::PowerCone;
        let cone_base = 3 + 2 * (m + na);
        let f = FORCE_SCALE_N;
        let mut ai = 0;
        let mut push = |a: &mut Vec<f64>, v: f64| {
            a[ai] = v;
            ai += 1;
        };
        let mut b_u0 = [0.0; 3];
        for (i, t) in thrusters.iter().enumerate() {
            let (sn, cs) = prev.azimuth_rad[i].sin_cos();
            let col = [cs, sn, (t.x_m * sn - t.y_m * cs) / l];
            for (k, c) in col.iter().enumerate() {
                push(&mut self.a, *c);
                b_u0[k] += c * prev.thrust_n[i] / f;
            }
            push(&mut self.a, 1.0);
            push(&mut self.a, -1.0);
            if cone {
                push(&mut self.a, -1.0);
            }
            self.b[3 + 2 * i] = bounds.du_max[i] / f;
            self.b[4 + 2 * i] = -bounds.du_min[i] / f;
            let u0 = prev.thrust_n[i] / f;
            let floor = (THRUST_FLOOR_FRACTION * t.max_thrust_n / f).max(1e-6);
            let w = s.power_weight[i];
            let change = 2.0 * s.thrust_change_weight;
            if cone {
                self.p[i] = change;
                self.q[i] = 0.0;
                let r = cone_base + 3 * i;
                self.b[r] = 0.0;
                self.b[r + 1] = 1.0;
                self.b[r + 2] = u0;
                self.p[m + na + 3 + i] = 0.0;
                self.q[m + na + 3 + i] = w;
            } else {
                self.p[i] = w * 0.75 / u0.abs().max(floor).sqrt() + change;
                self.q[i] = w * 1.5 * u0.signum() * u0.abs().sqrt();
            }
        }
        let grad = singularity_gradient(
            thrusters,
            prev,
            l,
            s.singularity_weight,
            s.singularity_epsilon,
        );
        for (j, &i) in self.az_thruster.iter().enumerate() {
            let t = &thrusters[i];
            let (sn, cs) = prev.azimuth_rad[i].sin_cos();
            let u0 = prev.thrust_n[i] / f;
            let floor = (THRUST_FLOOR_FRACTION * t.max_thrust_n / f).max(1e-6);
            let u_lin = if u0.abs() >= floor {
                u0
            } else if u0 < 0.0 {
                -floor
            } else {
                floor
            };
            for v in [
                -sn * u_lin,
                cs * u_lin,
                (t.x_m * cs + t.y_m * sn) * u_lin / l,
            ] {
                push(&mut self.a, v);
            }
            push(&mut self.a, 1.0);
            push(&mut self.a, -1.0);
            self.b[3 + 2 * (m + j)] = bounds.da_max[i];
            self.b[4 + 2 * (m + j)] = -bounds.da_min[i];
            self.p[m + j] = 2.0 * s.azimuth_change_weight;
            self.q[m + j] = grad[i];
        }
        for k in 0..3 {
            push(&mut self.a, 1.0);
            self.p[m + na + k] = 2.0 * s.slack_weight[k];
            self.q[m + na + k] = 0.0;
        }
        if cone {
            for _ in 0..m {
                push(&mut self.a, -1.0);
            }
        }
        let tau_scaled = [tau[0] / f, tau[1] / f, tau[2] / (f * l)];
        for k in 0..3 {
            self.b[k] = tau_scaled[k] - b_u0[k];
        }
    }
}

/// det(B Bᵀ) of the scaled configuration matrix at `azimuth`.
fn det_bbt(thrusters: &[ThrusterGeometry], azimuth: &[f64; MAX_THRUSTERS], l: f64) -> f64 {
    let mut g = [[0.0; 3]; 3];
    for (i, t) in thrusters.iter().enumerate() {
        let (sn, cs) = azimuth[i].sin_cos();
        let c = [cs, sn, (t.x_m * sn - t.y_m * cs) / l];
        for r in 0..3 {
            for k in 0..3 {
                g[r][k] += c[r] * c[k];
            }
        }
    }
    g[0][0] * (g[1][1] * g[2][2] - g[1][2] * g[2][1])
        - g[0][1] * (g[1][0] * g[2][2] - g[1][2] * g[2][0])
        + g[0][2] * (g[1][0] * g[2][1] - g[1][1] * g[2][0])
}

/// ∂/∂α_i of ρ / (ε + det(B Bᵀ)) for each rotatable thruster (0 for fixed ones).
pub fn singularity_gradient(
    thrusters: &[ThrusterGeometry],
    a: &Actuation,
    l: f64,
    rho: f64,
    eps: f64,
) -> [f64; MAX_THRUSTERS] {
    let mut grad = [0.0; MAX_THRUSTERS];
    if rho == 0.0 {
        return grad;
    }
    let d0 = det_bbt(thrusters, &a.azimuth_rad, l);
    const H: f64 = 1e-6;
    for (i, t) in thrusters.iter().enumerate() {
        if !t.rotatable {
            continue;
        }
        let mut plus = a.azimuth_rad;
        let mut minus = a.azimuth_rad;
        plus[i] += H;
        minus[i] -= H;
        let dd = (det_bbt(thrusters, &plus, l) - det_bbt(thrusters, &minus, l)) / (2.0 * H);
        grad[i] = -rho / (eps + d0).powi(2) * dd;
    }
    grad
}

fn solver_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(MAX_ITERATIONS)
        .tol_gap_abs(1e-7)
        .tol_gap_rel(1e-7)
        .tol_feas(1e-7)
        // The free slack makes every instance feasible: an infeasibility "certificate" can only
        // be false (seen with large slacks), so detection is switched off in effect.
        .tol_infeas_abs(1e-30)
        .tol_infeas_rel(1e-30)
        .reduced_tol_infeas_abs(1e-30)
        .reduced_tol_infeas_rel(1e-30)
        .build()
        .expect("static solver settings are valid")
}
