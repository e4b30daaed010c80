//! Two-way coupling with the particles, in MFIX-Exa's order for one fluid step:
//!
//! 1. particle volume deposited to the cell centres (trilinear), eps_g = 1 − eps_s;
//! 2. gas velocity, void fraction and local Sauter mean diameter interpolated to each
//!    particle (the same trilinear weights), its drag coefficient beta_p = V_p f;
//! 3. the gas step (advection, viscosity, gravity, projections);
//! 4. drag, implicit in the gas velocity, u = (u* + dt B v̄/(rho eps V)) / (1 + dt B/(rho
//!    eps V)) face by face with B = Σ_p w_pf beta_p and B v̄ = Σ_p w_pf beta_p v_p, inside a
//!    projection whose pressure correction is damped by the same factor (MFIX-Exa's
//!    approach: otherwise a dense bed's pressure drop is lost to the damping);
//! 5. the force on each particle, F = beta_p (Σ_f w_pf u_f − v_p) − V_p grad p, held fixed
//!    over the DEM substeps that follow.
//!
//! Steps 4 and 5 use the same weights w_pf and the same updated u_f, and Σ_f w_pf = 1 (the
//! weights of points outside the advanced faces are folded onto the nearest advanced face),
//! so the gas gains exactly the momentum the particles lose to drag. Sums over particles run
//! in stable-id order, so the result depends neither on storage order nor on threads.

use super::drag::{DragInput, DragLaw};
use super::grid::{Grid, CELL};
use super::pressure::{max_abs, Pcg, Poisson, SolveStats};
use super::project::{Projection, SolveTotals};
use super::GasStage;
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;
use std::ops::Range;

/// The smallest void fraction the gas is given (a deposition spike where particles pack
/// closer than a cell resolves must not close a cell).
pub const EPS_FLOOR: f64 = 0.1;

/// Scratch and diagnostics of the exchange (sized on first use, then reused).
#[derive(Clone, Debug, Default)]
pub struct Exchange {
    /// Storage index of each stable id.
    order: Vec<usize>,
    /// Particle volume and volume / diameter per cell (compact).
    vol: Vec<f64>,
    /// The smoothing system I − l² lap (Neumann at every face) and its solver.
    smoothing: Option<(Poisson, Pcg, Vec<f64>)>,
    vol_over_d: Vec<f64>,
    /// Drag coefficient beta_p (kg/s) per particle and the gas velocity its drag sees
    /// (storage order).
    beta: Vec<f64>,
    ug: Vec<DVec3>,
    /// Σ w beta and Σ w beta v_c per face of each component (padded).
    b: [Vec<f64>; 3],
    bv: [Vec<f64>; 3],
    /// Per-face 1/(1 + a) of the implicit drag, the projection that carries it and its
    /// pressure (relative, on top of the step's).
    factor: [Vec<f64>; 3],
    projection: Option<Projection>,
    pub(super) p_drag: Vec<f64>,
    /// Face pressure gradient of the total pressure (padded).
    grad: [Vec<f64>; 3],
    /// Momentum (kg m/s) the gas gained through drag in the last exchange, summed over its
    /// faces, and the momentum the particles gained from drag, summed over them.
    pub to_gas: DVec3,
    pub to_particles: DVec3,
}

impl Exchange {
    /// The implicit drag's pressure solves so far (none before the first coupled step).
    pub fn projection_totals(&self) -> SolveTotals {
        self.projection.as_ref().map_or_else(SolveTotals::default, |p| p.totals)
    }

    /// One implicit diffusion solve (1 − l² lap) vol' = vol, zero flux through every domain
    /// face: it spreads the deposit over about l and keeps its total.
    fn smooth(&mut self, g: &Grid, l: f64) {
        let cells = g.cells();
        let (a, pcg, b) = self.smoothing.get_or_insert_with(|| {
            let w = [0, 1, 2].map(|a| vec![l * l / (g.h[a] * g.h[a]); cells]);
            (Poisson::new(g.n, g.periodic, &w, &vec![1.0; cells]), Pcg::new(cells), vec![0.0; cells])
        });
        b.copy_from_slice(&self.vol);
        let tol = 1e-13 * max_abs(b);
        pcg.solve(a, b, &mut self.vol, tol, 10 * cells);
    }
}

/// Trilinear weights of point x on the grid of component c (`CELL`: the cell centres),
/// folded onto the index ranges `keep` (periodic axes wrap). The 8 weights sum to 1.
fn weights(g: &Grid, c: usize, keep: &[Range<isize>; 3], x: DVec3) -> [(usize, f64); 8] {
    let mut idx = [[0isize; 2]; 3];
    let mut t = [0.0; 3];
    for a in 0..3 {
        let s = (x[a] - g.lo[a]) / g.h[a] - if a == c { 0.0 } else { 0.5 };
        let i0 = s.floor();
        t[a] = s - i0;
        for (k, i) in [i0 as isize, i0 as isize + 1].into_iter().enumerate() {
            let n = g.n[a] as isize;
            idx[a][k] = if g.periodic[a] { i.rem_euclid(n) } else { i.clamp(keep[a].start, keep[a].end - 1) };
        }
    }
    let mut out = [(0, 0.0); 8];
    for (m, o) in out.iter_mut().enumerate() {
        let b = [m & 1, (m >> 1) & 1, (m >> 2) & 1];
        let w = (0..3).map(|a| if b[a] == 1 { t[a] } else { 1.0 - t[a] }).product();
        *o = (g.at(idx[0][b[0]], idx[1][b[1]], idx[2][b[2]]), w);
    }
    out
}

fn volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

impl GasStage {
    /// One coupled fluid step of length dt (see the module text): updates the gas and writes
    /// the gas force on each particle (storage order) into `force`.
    pub fn couple(&mut self, particles: &Particles, law: DragLaw, dt: f64, force: &mut [DVec3]) -> SolveStats {
        let n = particles.len();
        assert_eq!(force.len(), n);
        self.deposit_volume(particles);
        self.drag_coefficients(particles, law);
        self.step(dt);
        let stats = self.implicit_drag(particles, dt);
        self.particle_forces(particles, force);
        stats
    }

    /// Step 1: eps_g from the deposited particle volume.
    fn deposit_volume(&mut self, particles: &Particles) {
        let g = self.cfg.grid.clone();
        let x = &mut self.exchange;
        let cells = g.cells();
        x.order.resize(particles.len(), 0);
        for (i, &id) in particles.id.iter().enumerate() {
            x.order[id as usize] = i;
        }
        x.vol.clear();
        x.vol.resize(cells, 0.0);
        x.vol_over_d.clear();
        x.vol_over_d.resize(cells, 0.0);
        let keep = [0, 1, 2].map(|a| 0..g.n[a] as isize);
        for &i in &x.order {
            let (r, v) = (particles.radius[i], volume(particles.radius[i]));
            for (p, w) in weights(&g, CELL, &keep, particles.pos[i]) {
                let c = g.cell(g.coord(p));
                x.vol[c] += w * v;
                x.vol_over_d[c] += w * v / (2.0 * r);
            }
        }
        if self.cfg.smoothing > 0.0 {
            x.smooth(&g, self.cfg.smoothing);
        }
        let cell_volume = g.cell_volume();
        for k in 0..g.n[2] as isize {
            for j in 0..g.n[1] as isize {
                for i in 0..g.n[0] as isize {
                    let c = g.cell([i, j, k]);
                    self.eps[g.at(i, j, k)] = (1.0 - x.vol[c] / cell_volume).max(EPS_FLOOR);
                }
            }
        }
        self.eps_changed();
    }

    /// Step 2: beta_p from the gas around each particle at the start of the step.
    fn drag_coefficients(&mut self, particles: &Particles, law: DragLaw) {
        let g = &self.cfg.grid;
        let (rho, mu) = (self.cfg.density, self.cfg.viscosity);
        let cells = [0, 1, 2].map(|a| 0..g.n[a] as isize);
        let x = &mut self.exchange;
        x.beta.resize(particles.len(), 0.0);
        let (u, eps, vol, vod, active) = (&self.u, &self.eps, &x.vol, &x.vol_over_d, &self.active);
        crate::team::for_each(x.beta.par_iter_mut().enumerate(), |(i, beta)| {
            let pos = particles.pos[i];
            let ug = DVec3::from_array(
                [0, 1, 2].map(|c| weights(g, c, &active[c], pos).iter().map(|&(p, w)| w * u[c][p]).sum()),
            );
            let (mut e, mut sauter) = (0.0, 0.0);
            for (p, w) in weights(g, CELL, &cells, pos) {
                let c = g.cell(g.coord(p));
                e += w * eps[p];
                sauter += w * if vod[c] > 0.0 { vol[c] / vod[c] } else { 0.0 };
            }
            let d = 2.0 * particles.radius[i];
            let q = DragInput { eps: e, rho, mu, slip: (ug - particles.vel[i]).length(), d, d_sauter: sauter.max(0.0) };
            *beta = volume(particles.radius[i]) * law.f(&q);
        });
    }

    /// Step 4: drag on the gas, implicit and inside the projection: with a = dt B/(rho eps V)
    /// per face, u = (u' + a v̄ − (dt/rho) G p_d)/(1 + a), div(eps u) = 0. The drag impulse on
    /// the gas is then dt (B v̄ − B u) with the final u, which the particles see too.
    fn implicit_drag(&mut self, particles: &Particles, dt: f64) -> SolveStats {
        let g = &self.cfg.grid;
        let x = &mut self.exchange;
        for c in 0..3 {
            x.b[c].clear();
            x.b[c].resize(g.len(), 0.0);
            x.bv[c].clear();
            x.bv[c].resize(g.len(), 0.0);
            x.factor[c].clear();
            x.factor[c].resize(g.len(), 1.0);
            for &i in &x.order {
                let (beta, v) = (x.beta[i], particles.vel[i][c]);
                for (p, w) in weights(g, c, &self.active[c], particles.pos[i]) {
                    x.b[c][p] += w * beta;
                    x.bv[c][p] += w * beta * v;
                }
            }
        }
        let (rho, vol) = (self.cfg.density, g.cell_volume());
        for c in 0..3 {
            let [ri, rj, rk] = self.active[c].clone();
            for k in rk {
                for j in rj.clone() {
                    for i in ri.clone() {
                        let p = g.at(i, j, k);
                        if x.b[c][p] == 0.0 {
                            continue;
                        }
                        // eps rho V du/dt = Σ w beta (v_p − u), backward Euler in u
                        let m = rho * self.eps_face[c][p] * vol;
                        let a = dt * x.b[c][p] / m;
                        self.u[c][p] = (self.u[c][p] + dt * x.bv[c][p] / m) / (1.0 + a);
                        x.factor[c][p] = 1.0 / (1.0 + a);
                    }
                }
            }
        }
        let bc = &self.cfg.boundaries;
        bc.wrap_faces(g, &mut x.factor); // face n of a periodic axis is face 0
        let proj = x.projection.get_or_insert_with(|| Projection::new(g, bc, &self.eps_face, self.cfg.preconditioner));
        proj.update_damped(g, bc, &self.eps_face, &x.factor);
        x.p_drag.resize(g.cells(), 0.0);
        let stats = proj.project(g, bc, &self.eps_face, rho, dt, &mut self.u, &mut x.p_drag, false);
        // the drag impulse on the gas, face by face, with the final velocity
        let mut to_gas = DVec3::ZERO;
        for c in 0..3 {
            for (p, &b) in x.b[c].iter().enumerate() {
                if b != 0.0 {
                    to_gas[c] += dt * (x.bv[c][p] - b * self.u[c][p]);
                }
            }
        }
        x.to_gas = to_gas;
        // the gas velocity each particle's drag sees: the same u_f and weights
        x.ug.resize(particles.len(), DVec3::ZERO);
        let (u, active) = (&self.u, &self.active);
        crate::team::for_each(x.ug.par_iter_mut().enumerate(), |(i, ug)| {
            let pos = particles.pos[i];
            *ug = DVec3::from_array(
                [0, 1, 2].map(|c| weights(g, c, &active[c], pos).iter().map(|&(p, w)| w * u[c][p]).sum()),
            );
        });
        x.to_particles =
            x.order.iter().map(|&i| dt * x.beta[i] * (x.ug[i] - particles.vel[i])).fold(DVec3::ZERO, |a, b| a + b);
        stats
    }

    /// Step 5: F = beta_p (u_g@p − v_p) − V_p grad p, with u_g@p as the drag step saw it.
    fn particle_forces(&mut self, particles: &Particles, force: &mut [DVec3]) {
        let g = &self.cfg.grid;
        let x = &mut self.exchange;
        // face gradient of the total pressure (relative; the reference level has none)
        for c in 0..3 {
            x.grad[c].clear();
            x.grad[c].resize(g.len(), 0.0);
        }
        let total = |q: [isize; 3]| self.p[g.cell(q)] + x.p_drag[g.cell(q)];
        for (c, grad) in x.grad.iter_mut().enumerate() {
            let [ri, rj, rk] = self.active[c].clone();
            for k in rk {
                for j in rj.clone() {
                    for i in ri.clone() {
                        let q = [i, j, k];
                        let mut below = q;
                        below[c] -= 1;
                        let n = g.n[c] as isize;
                        let h = g.h[c];
                        grad[g.at(i, j, k)] = if q[c] > 0 && q[c] < n {
                            (total(q) - total(below)) / h
                        } else if g.periodic[c] {
                            below[c] = n - 1;
                            (total(q) - total(below)) / h
                        } else {
                            // an outlet face: the boundary value half a cell out
                            let pb = self.cfg.boundaries.faces[c][usize::from(q[c] == n)].outlet_pressure()
                                - self.projection.reference();
                            if q[c] == 0 {
                                (total(q) - pb) / (0.5 * h)
                            } else {
                                below[c] = n - 1;
                                (pb - total(below)) / (0.5 * h)
                            }
                        };
                    }
                }
            }
        }
        let (grad, beta, ug) = (&x.grad, &x.beta, &x.ug);
        crate::team::for_each(force.par_iter_mut().enumerate(), |(i, f)| {
            let pos = particles.pos[i];
            let gp = DVec3::from_array(
                [0, 1, 2].map(|c| weights(g, c, &self.active[c], pos).iter().map(|&(p, w)| w * grad[c][p]).sum()),
            );
            *f = beta[i] * (ug[i] - particles.vel[i]) - volume(particles.radius[i]) * gp;
        });
    }
}

/// The gas as a stage of the step loop: one coupled fluid step every `nsub` DEM steps, with
/// nsub = max(1, floor(dt_gas / dt_DEM)) and dt_fluid = nsub dt_DEM. The DEM step stays the
/// scene's (it is fixed by the contacts); MFIX-Exa instead shrinks the DEM step to
/// dt_fluid / ceil(dt_fluid / dt_DEM), which would make dt vary from step to step here.
#[derive(Clone, Debug)]
pub struct GasCoupling {
    pub gas: GasStage,
    pub law: DragLaw,
    /// The gas force on each particle (storage order), for the next `nsub` DEM steps.
    force: Vec<DVec3>,
    /// The DEM step at which the next fluid step is due.
    due: u64,
    /// Fluid steps taken and DEM substeps of the last one.
    pub fluid_steps: u64,
    pub nsub: u64,
    /// The last pressure solve's statistics.
    pub last: SolveStats,
}

/// The coupling's part of a checkpoint: the gas, when the next fluid step is due, the counts.
/// (The force it left on the particles lives in the contact stage's external force.)
#[derive(Clone, Debug, PartialEq)]
pub struct CouplingState {
    pub gas: super::GasState,
    pub due: u64,
    pub fluid_steps: u64,
    pub nsub: u64,
}

impl GasCoupling {
    pub fn state(&self) -> CouplingState {
        CouplingState { gas: self.gas.state(), due: self.due, fluid_steps: self.fluid_steps, nsub: self.nsub }
    }

    pub fn restore(&mut self, s: CouplingState) -> Result<(), String> {
        self.gas.restore(s.gas)?;
        self.due = s.due;
        self.fluid_steps = s.fluid_steps;
        self.nsub = s.nsub;
        Ok(())
    }

    pub fn new(gas: GasStage, law: DragLaw) -> Self {
        GasCoupling { gas, law, force: Vec::new(), due: 0, fluid_steps: 0, nsub: 0, last: SolveStats::default() }
    }

    /// Before the forces of DEM step `step` (of length `dt`): the fluid step, when it is due.
    /// Returns the new particle forces when it ran.
    pub fn before_forces(&mut self, particles: &Particles, step: u64, dt: f64) -> Option<&[DVec3]> {
        if step < self.due {
            return None;
        }
        self.nsub = ((self.gas.max_dt() / dt).floor() as u64).max(1);
        self.force.resize(particles.len(), DVec3::ZERO);
        self.last = self.gas.couple(particles, self.law, self.nsub as f64 * dt, &mut self.force);
        self.due = step + self.nsub;
        self.fluid_steps += 1;
        Some(&self.force)
    }
}
