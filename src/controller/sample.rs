//! Sampling the particle size distribution per box: the controller's view of the scene.

use crate::neighbor::BoxLayout;
use crate::particles::Particles;
use polydem_strategies::PsdSample;

/// What one sampling pass learns about every box.
pub struct BoxSamples {
    pub samples: Vec<PsdSample>,
    /// Halo particles (images included) each box bins beside its own.
    pub halo: Vec<u64>,
    /// The whole domain as one box.
    pub global: PsdSample,
}

/// Radius histograms (log bins over the scene's whole radius range, the same in every box,
/// so that neighboring boxes' binnings can be compared edge for edge), the species present,
/// and the halo size of every box.
pub fn sample_boxes(p: &Particles, layout: &BoxLayout, range: (f64, f64), bins: usize, skin: f64) -> BoxSamples {
    let n_boxes = layout.n_boxes();
    let n_species = p.species.iter().map(|&s| s as usize + 1).max().unwrap_or(0);
    let mut radii: Vec<Vec<f64>> = vec![Vec::new(); n_boxes];
    let mut species = vec![(f64::INFINITY, 0.0f64); n_boxes * n_species];
    let mut halo = vec![0u64; n_boxes];
    let mut all_species = vec![(f64::INFINITY, 0.0f64); n_species];
    let r_max = range.1;
    for i in 0..p.len() {
        let (x, r) = (p.pos[i], p.radius[i]);
        let c = layout.coords(x);
        let b = layout.index(c);
        radii[b].push(r);
        let s = &mut species[b * n_species + p.species[i] as usize];
        *s = (s.0.min(r), s.1.max(r));
        let s = &mut all_species[p.species[i] as usize];
        *s = (s.0.min(r), s.1.max(r));
        layout.for_each_halo(x, c, r + r_max + skin, |h| halo[h.box_index] += 1);
    }
    let volume = layout.box_volume();
    let present = |s: &[(f64, f64)]| s.iter().copied().filter(|s| s.0 <= s.1).collect::<Vec<_>>();
    let global = PsdSample::from_radii(
        p.radius.iter().copied(),
        range.0,
        range.1,
        bins,
        volume * n_boxes as f64,
        skin,
        present(&all_species),
    );
    let samples = radii
        .into_iter()
        .enumerate()
        .map(|(b, r)| {
            PsdSample::from_radii(
                r,
                range.0,
                range.1,
                bins,
                volume,
                skin,
                present(&species[b * n_species..(b + 1) * n_species]),
            )
        })
        .collect();
    BoxSamples { samples, halo, global }
}
