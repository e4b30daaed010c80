//! The payload layout: every stored type as its fields in order. Changing anything here
//! changes the format: bump [`crate::codec::VERSION`]. The particles and the prescribed
//! motions are encoded in `sim::snapshot`, whose scene fingerprint hashes them too (`sim`
//! does not depend on `checkpoint`).

use super::Checkpoint;
use crate::codec::{codec_struct, Codec, Encode, Reader, Writer};
use crate::contact::{ContactStats, HistoryKey, PairHistory, WallHistoryKey};
use crate::controller::{ControllerReport, ControllerSnapshot, Decision, Loop, Pending, Scope, SearchKind, Why};
use crate::gas::couple::CouplingState;
use crate::gas::GasState;
use crate::guard::EnergyHistory;
use crate::neighbor::{BoxBinning, BuildStats, Cross};
use crate::sim::SimState;
use polydem_strategies::{CostModel, Counts};

codec_struct!(Checkpoint { fingerprint, scene, wall_seconds, state });
codec_struct!(SimState {
    steps,
    time,
    drifts,
    kicked,
    forces_current,
    max_speed,
    particles,
    pair_history,
    wall_history,
    prescribed,
    contact_stats,
    rebuilds,
    displacement_checks,
    candidate_tests,
    last_build,
    stage_seconds,
    guard,
    search,
    gas,
    step_control,
    drift_time,
    done,
});
codec_struct!(CouplingState { gas, due, fluid_steps, nsub });
codec_struct!(GasState { u, p, p_drag, eps, time, steps });
codec_struct!(PairHistory { slide, roll });
codec_struct!(HistoryKey { id_a, id_b, history });
codec_struct!(WallHistoryKey { id, wall, history });
codec_struct!(ContactStats { contacts, wall_contacts, max_overlap_ratio, max_overlap_ids, elastic_energy, excess });
codec_struct!(EnergyHistory { initial, lowest, last });
codec_struct!(BuildStats { candidate_tests, pairs });

codec_struct!(ControllerSnapshot {
    grids,
    cost,
    observations,
    builds,
    step,
    decisions,
    report,
    trials,
    kind,
    loops,
    scope_loop,
    global_loop,
    last_global,
    interval,
    next_control,
});
codec_struct!(Loop { correction, misses, hold, reverts, recent, pending });
codec_struct!(BoxBinning { edges, cross });
codec_struct!(Pending { decision, predicted, revert_to, skip, seen, window });
codec_struct!(SearchKind { hierarchy, binned_s, hierarchy_s, trial, since, binned_predicted });
codec_struct!(CostModel { per_test, per_entry, per_particle, per_halo, per_stencil, per_cell, per_grid });
codec_struct!(Counts {
    candidate_tests,
    list_entries,
    particles_binned,
    halo_binned,
    stencil_visits,
    grid_cells,
    grids
});
codec_struct!(Decision {
    step,
    build,
    scope,
    particles,
    halo,
    proposed,
    proposed_cross,
    edges,
    cross,
    regrid,
    why,
    predicted_before_s,
    predicted_after_s,
    measured_before_s,
    measured_after_s,
    counted_before_s,
    counted_after_s,
});
codec_struct!(ControllerReport {
    strategy,
    boxes,
    box_dims,
    controls,
    regrids,
    boxed_builds,
    builds,
    overhead_s,
    trial_builds,
    build_s,
    hierarchy_builds,
    final_types,
    cost_model,
    calibrated_for,
});

impl Encode for Scope {
    fn put(&self, w: &mut Writer) {
        let (tag, b) = match *self {
            Scope::Box(b) => (0u8, b),
            Scope::Global => (1, 0),
            Scope::PerBox => (2, 0),
            Scope::Hierarchy => (3, 0),
            Scope::Binned => (4, 0),
        };
        w.put(&tag).put(&b);
    }
}

impl Encode for Why {
    fn put(&self, w: &mut Writer) {
        let all = [Why::Regrid, Why::Kept, Why::Held, Why::Reverted, Why::GlobalGrids, Why::Trial];
        let tag = all.iter().position(|x| x == self).expect("every reason is listed") as u8;
        w.put(&tag);
    }
}

impl Codec for Why {
    fn get(r: &mut Reader) -> Result<Self, String> {
        let all = [Why::Regrid, Why::Kept, Why::Held, Why::Reverted, Why::GlobalGrids, Why::Trial];
        let tag: u8 = r.get()?;
        all.get(tag as usize).copied().ok_or_else(|| format!("malformed: decision reason {tag}"))
    }
}

impl Codec for Scope {
    fn get(r: &mut Reader) -> Result<Self, String> {
        let (tag, b): (u8, usize) = (r.get()?, r.get()?);
        match tag {
            0 => Ok(Scope::Box(b)),
            1 => Ok(Scope::Global),
            2 => Ok(Scope::PerBox),
            3 => Ok(Scope::Hierarchy),
            4 => Ok(Scope::Binned),
            t => Err(format!("malformed: decision scope {t}")),
        }
    }
}

impl Encode for Cross {
    fn put(&self, w: &mut Writer) {
        w.put(&(*self == Cross::Down));
    }
}

impl Codec for Cross {
    fn get(r: &mut Reader) -> Result<Self, String> {
        Ok(if r.get::<bool>()? { Cross::Down } else { Cross::Up })
    }
}
