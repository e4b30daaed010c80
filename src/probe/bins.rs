//! A `bins` probe: a row of collection bins, the mass of each species whose centres lie in
//! each interval of `edges` along an axis (within a region), and its mass fractions.

use crate::particles::Particles;
use glam::DVec3;
use serde::Serialize;
use std::io::Write;

/// Collection bins: intervals `edges[k]..edges[k + 1]` along `axis`, counting the free
/// particles (never wall particles) whose centre lies in the box `lo..hi` too.
#[derive(Clone, Debug, PartialEq)]
pub struct BinsProbe {
    pub name: String,
    pub axis: usize,
    pub edges: Vec<f64>,
    pub lo: DVec3,
    pub hi: DVec3,
}

/// One reading of a [`BinsProbe`] (the run summary holds the last one).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BinsReading {
    pub name: String,
    pub axis: &'static str,
    pub edges: Vec<f64>,
    /// The free species, in the order of the columns below.
    pub species: Vec<String>,
    /// `mass[bin][species]` (kg).
    pub mass: Vec<Vec<f64>>,
    /// `fraction[bin][species]`: mass fractions, each non-empty bin's summing to 1 (all 0 in
    /// an empty bin).
    pub fraction: Vec<Vec<f64>>,
}

impl BinsProbe {
    /// The bin holding `x`, if any (a centre on an inner edge belongs to the bin above it).
    fn bin(&self, x: DVec3) -> Option<usize> {
        let inside = (0..3).all(|a| x[a] >= self.lo[a] && x[a] < self.hi[a]);
        let c = x[self.axis];
        let last = self.edges.len() - 1;
        if !inside || c < self.edges[0] || c >= self.edges[last] {
            return None;
        }
        Some(self.edges.partition_point(|&e| e <= c) - 1)
    }

    /// The masses and mass fractions per bin of the species `free` (indices and names), summed
    /// in stable-id order so the reading does not depend on the storage order.
    pub fn read(&self, p: &Particles, free: &[(u16, String)]) -> BinsReading {
        let mut column = vec![None; free.iter().map(|&(s, _)| s as usize + 1).max().unwrap_or(0)];
        for (k, &(s, _)) in free.iter().enumerate() {
            column[s as usize] = Some(k);
        }
        let mut mass = vec![vec![0.0; free.len()]; self.edges.len() - 1];
        for i in p.id_order() {
            let col = column.get(p.species[i] as usize).copied().flatten();
            if let (Some(col), Some(bin), true) = (col, self.bin(p.pos[i]), p.inv_mass[i] > 0.0) {
                mass[bin][col] += p.mass[i];
            }
        }
        let fraction = mass
            .iter()
            .map(|m| {
                let total: f64 = m.iter().sum();
                m.iter().map(|&x| if total > 0.0 { x / total } else { 0.0 }).collect()
            })
            .collect();
        BinsReading {
            name: self.name.clone(),
            axis: ["x", "y", "z"][self.axis],
            edges: self.edges.clone(),
            species: free.iter().map(|(_, n)| n.clone()).collect(),
            mass,
            fraction,
        }
    }
}

impl BinsReading {
    /// The CSV header of [`Self::write_rows`].
    pub fn header(species: &[String]) -> String {
        let mut h = String::from("step,time,bin,lo,hi,total_mass");
        for prefix in ["mass", "fraction"] {
            for s in species {
                h.push_str(&format!(",{}", crate::csv::field(&format!("{prefix}_{s}"))));
            }
        }
        h
    }

    /// One row per bin: step, time, bin, its edges, the total mass, the masses and fractions.
    pub fn write_rows(&self, out: &mut impl Write, step: u64, time: f64) -> std::io::Result<()> {
        for (k, (m, f)) in self.mass.iter().zip(&self.fraction).enumerate() {
            write!(out, "{step},{time:e},{k},{:e},{:e},{:e}", self.edges[k], self.edges[k + 1], m.iter().sum::<f64>())?;
            for x in m.iter().chain(f) {
                write!(out, ",{x:e}")?;
            }
            writeln!(out)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::ParticleInit;

    #[test]
    fn bins_count_free_particles_in_their_interval_and_region() {
        let mut p = Particles::default();
        let mut add = |x: f64, z: f64, species: u16, density: f64| {
            let position = DVec3::new(x, 0.5, z);
            p.push(&ParticleInit {
                species,
                radius: 0.01,
                density,
                position,
                velocity: DVec3::ZERO,
                omega: DVec3::ZERO,
                flags: 0,
            });
        };
        add(0.05, 0.1, 1, 1000.0); // bin 0
        add(0.15, 0.1, 1, 1000.0); // bin 1
        add(0.15, 0.1, 2, 3000.0); // bin 1
        add(0.10, 0.1, 2, 1000.0); // on the inner edge: bin 1
        add(0.15, 0.9, 1, 1000.0); // above the region
        add(0.25, 0.1, 1, 1000.0); // past the last edge
        p.inv_mass[0] = 0.0; // a wall particle is never collected
        p.species[0] = 0;
        let probe = BinsProbe {
            name: "bins".into(),
            axis: 0,
            edges: vec![0.0, 0.1, 0.2],
            lo: DVec3::ZERO,
            hi: DVec3::new(1.0, 1.0, 0.5),
        };
        let r = probe.read(&p, &[(1, "a".into()), (2, "b".into())]);
        let m = p.mass[1];
        assert_eq!(r.mass, vec![vec![0.0, 0.0], vec![m, 4.0 * m]]);
        assert_eq!(r.fraction, vec![vec![0.0, 0.0], vec![0.2, 0.8]]);
        let mut csv = Vec::new();
        r.write_rows(&mut csv, 7, 0.5).unwrap();
        let text = String::from_utf8(csv).unwrap();
        assert_eq!(text.lines().count(), 2);
        assert!(text.lines().nth(1).unwrap().starts_with("7,5e-1,1,1e-1,2e-1,"), "{text}");
        assert_eq!(
            BinsReading::header(&r.species),
            "step,time,bin,lo,hi,total_mass,mass_a,mass_b,fraction_a,fraction_b"
        );
    }
}
