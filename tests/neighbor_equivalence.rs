//! Every grid strategy (single grid, multi-grid, the hierarchical grid searched top-down;
//! size-aware and paper cutoffs) lists exactly
//! the pairs the O(N²) reference finds (paper rules: a superset of them), on random
//! polydisperse configurations (size ratios up to 20, particles straddling cell edges and
//! periodic boundaries), and each pair once under the lower stable id. The per-box search
//! of the dynamic controller is held to the same: random box layouts, a random binning in
//! every box, pairs across box faces and periodic images found once.

use polydem::domain::Domain;
use polydem::neighbor::{
    BoxBinning, BoxLayout, BoxedMultiGrid, BruteForce, Cross, CutoffRule, MultiGrid, NeighborList, NeighborSearch,
    SingleGrid, TypeMap,
};
use polydem::particles::{ParticleInit, Particles};
use polydem::DVec3;
use proptest::prelude::*;

fn particles(cloud: &[(f64, f64, f64, f64)], lo: DVec3, len: DVec3, species: impl Fn(f64) -> u16) -> Particles {
    with_fixed(cloud, lo, len, species, |_, _| false)
}

/// As [`particles`], particle k of species s fixed where `fixed(k, s)`.
fn with_fixed(
    cloud: &[(f64, f64, f64, f64)],
    lo: DVec3,
    len: DVec3,
    species: impl Fn(f64) -> u16,
    fixed: impl Fn(usize, u16) -> bool,
) -> Particles {
    let mut p = Particles::default();
    for (k, &(x, y, z, r)) in cloud.iter().enumerate() {
        let s = species(r);
        p.push(&ParticleInit {
            species: s,
            radius: r,
            density: 1000.0,
            position: lo + DVec3::new(x, y, z) * len,
            velocity: DVec3::ZERO,
            omega: DVec3::ZERO,
            flags: if fixed(k, s) { polydem::particles::flags::FIXED } else { 0 },
        });
    }
    p
}

/// Pairs as sorted (id_a, id_b).
fn id_pairs(p: &Particles, list: &NeighborList) -> Vec<(u32, u32)> {
    let mut v: Vec<_> = list
        .sorted_pairs()
        .into_iter()
        .map(|(i, j)| {
            let (a, b) = (p.id[i as usize], p.id[j as usize]);
            (a.min(b), a.max(b))
        })
        .collect();
    v.sort_unstable();
    v
}

/// Each pair sits under the lower stable id, and the per-entry owners match the CSR rows.
fn owners_have_lower_ids(p: &Particles, list: &NeighborList) -> bool {
    list.owners().len() == list.pairs()
        && (0..list.particles()).all(|i| {
            list.range(i).all(|e| list.owners()[e] as usize == i && p.id[i] < p.id[list.neighbors()[e] as usize])
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn grid_strategies_find_exactly_the_brute_force_pairs(
        unit in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 2..250),
        ratio in 1.0f64..20.0,
        skin_frac in 0.0f64..1.0,
        periodic in prop::array::uniform3(any::<bool>()),
        box_factor in prop::array::uniform3(2.05f64..6.0),
        fill in prop::array::uniform3(0.05f64..1.0),
        walls in 0u8..3,
        shuffle in any::<u64>(),
    ) {
        let r_max = 1.0e-3;
        let r_min = r_max / ratio;
        let skin = skin_frac * r_min;
        let cutoff = 2.0 * r_max + skin;
        let len = DVec3::new(box_factor[0], box_factor[1], box_factor[2]) * cutoff;
        let lo = DVec3::new(-0.3, 0.1, 2.0) * cutoff;
        // radii log-uniform in [r_min, r_max]; every fourth particle placed on a cell or box edge;
        // the particles fill a corner of the domain (`fill` of each side: grids over their
        // bounding box, queries from outside it)
        let cloud: Vec<_> = unit.iter().enumerate().map(|(k, &(x, y, z, u))| {
            let r = r_min * ratio.powf(u);
            let x = if k % 4 == 0 { (x * 4.0).round() / 4.0 } else { x };
            (x.min(0.999_999) * fill[0], y * fill[1], z * fill[2], r)
        }).collect();
        // three species by radius band (the last band also takes a few of the smallest); fixed
        // particles: none, the whole smallest band (a wall type), or every third particle
        let band = |r: f64| ((r / r_min).ln() / ratio.ln().max(1e-12) * 2.999).floor() as u16;
        let fixed = |k: usize, s: u16| match walls {
            0 => false,
            1 => s == 0,
            _ => k.is_multiple_of(3),
        };
        let mut p = with_fixed(&cloud, lo, len, band, fixed);
        let domain = Domain::new(lo, lo + len, periodic);
        // an arbitrary storage order: the list must not depend on it
        let n = p.len();
        let mut perm: Vec<u32> = (0..n as u32).collect();
        let mut s = shuffle;
        for k in (1..n).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            perm.swap(k, (s >> 33) as usize % (k + 1));
        }
        p.permute(&perm);

        let mut reference = NeighborList::default();
        BruteForce.build(&p, &domain, skin, &mut reference);
        let mut grid = NeighborList::default();
        let stats = SingleGrid::new(CutoffRule::SizeAware).build(&p, &domain, skin, &mut grid);
        prop_assert_eq!(id_pairs(&p, &grid), id_pairs(&p, &reference));
        prop_assert!(owners_have_lower_ids(&p, &grid));
        prop_assert_eq!(stats.pairs as usize, grid.pairs());

        // the paper rule lists a superset (3 R_max for every pair) that still contains them all
        let mut paper = NeighborList::default();
        SingleGrid::new(CutoffRule::Paper).build(&p, &domain, skin, &mut paper);
        let paper_pairs = id_pairs(&p, &paper);
        for pair in id_pairs(&p, &reference) {
            prop_assert!(paper_pairs.binary_search(&pair).is_ok());
        }
        prop_assert!(owners_have_lower_ids(&p, &paper));

        // multi-grid: per species, and by radius edges that split the range in two
        for (name, types) in [
            ("per-species", TypeMap::PerSpecies),
            ("edges", TypeMap::RadiusEdges(vec![r_min * ratio.sqrt()])),
        ] {
            let mut mg = NeighborList::default();
            MultiGrid::new(CutoffRule::SizeAware, types.clone()).build(&p, &domain, skin, &mut mg);
            prop_assert_eq!(id_pairs(&p, &mg), id_pairs(&p, &reference), "multi-grid {}", name);
            prop_assert!(owners_have_lower_ids(&p, &mg));
            let mut mgp = NeighborList::default();
            MultiGrid::new(CutoffRule::Paper, types).build(&p, &domain, skin, &mut mgp);
            let mgp_pairs = id_pairs(&p, &mgp);
            for pair in id_pairs(&p, &reference) {
                prop_assert!(mgp_pairs.binary_search(&pair).is_ok(), "multi-grid-paper {} misses {:?}", name, pair);
            }
            // the paper multi-grid list never holds more than the paper single-grid list
            prop_assert!(mgp_pairs.len() <= paper_pairs.len());
        }

        // the hierarchical grid (searched top-down): its own levels, the same edges as above,
        // and a fine geometric hierarchy (every level pair scanned over a ball); with the
        // paper rule a superset
        let fine: Vec<f64> = (1..).map(|k| r_min * 1.3f64.powi(k)).take_while(|&e| e < r_max).collect();
        for (name, mut search) in [
            ("hgrid", MultiGrid::hgrid()),
            ("down, edges", MultiGrid::with_cross(CutoffRule::SizeAware, TypeMap::RadiusEdges(vec![r_min * ratio.sqrt()]), Cross::Down)),
            ("down, fine levels", MultiGrid::with_cross(CutoffRule::SizeAware, TypeMap::RadiusEdges(fine.clone()), Cross::Down)),
            ("down, per species", MultiGrid::with_cross(CutoffRule::SizeAware, TypeMap::PerSpecies, Cross::Down)),
        ] {
            let mut h = NeighborList::default();
            let stats = search.build(&p, &domain, skin, &mut h);
            prop_assert_eq!(id_pairs(&p, &h), id_pairs(&p, &reference), "{}", name);
            prop_assert!(owners_have_lower_ids(&p, &h));
            prop_assert_eq!(stats.pairs as usize, h.pairs());
        }
        let mut hp = NeighborList::default();
        MultiGrid::with_cross(CutoffRule::Paper, TypeMap::RadiusEdges(fine), Cross::Down).build(&p, &domain, skin, &mut hp);
        let hp_pairs = id_pairs(&p, &hp);
        for pair in id_pairs(&p, &reference) {
            prop_assert!(hp_pairs.binary_search(&pair).is_ok(), "hgrid-paper misses {:?}", pair);
        }
    }

    #[test]
    fn per_box_binnings_find_exactly_the_brute_force_pairs(
        unit in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 2..250),
        ratio in 1.0f64..20.0,
        skin_frac in 0.0f64..1.0,
        periodic in prop::array::uniform3(any::<bool>()),
        box_factor in prop::array::uniform3(2.05f64..7.0),
        box_edge in 1.0f64..3.0,
        binnings in prop::collection::vec(prop::collection::vec(0.0f64..1.0, 0..4), 1..400),
        top_down in prop::collection::vec(any::<bool>(), 1..64),
    ) {
        let r_max = 1.0e-3;
        let r_min = r_max / ratio;
        let skin = skin_frac * r_min;
        let cutoff = 2.0 * r_max + skin;
        let len = DVec3::new(box_factor[0], box_factor[1], box_factor[2]) * cutoff;
        let lo = DVec3::new(0.2, -0.7, 1.0) * cutoff;
        let cloud: Vec<_> = unit.iter().enumerate().map(|(k, &(x, y, z, u))| {
            // every fifth particle of the largest radius: ties in the (radius, id) order
            let r = if k % 5 == 1 { r_max } else { r_min * ratio.powf(u) };
            // every third particle on a box or cell face, some radii exactly on an edge below
            let y = if k % 3 == 0 { (y * 6.0).round() / 6.0 } else { y };
            (x, y.min(0.999_999), z, r)
        }).collect();
        let p = particles(&cloud, lo, len, |_| 0);
        let domain = Domain::new(lo, lo + len, periodic);
        let layout = BoxLayout::new(&domain, box_edge * cutoff, cutoff);
        let n_boxes = layout.n_boxes();
        // a binning per box: up to three edges, log-uniform in the radius range (or a radius),
        // searched bottom-up or top-down
        let edges: Vec<BoxBinning> = (0..n_boxes).map(|b| {
            let mut e: Vec<f64> = binnings[b % binnings.len()].iter().enumerate().map(|(k, &u)| {
                if k == 0 && u < 0.2 { cloud[b % cloud.len()].3 } else { r_min * ratio.powf(u) }
            }).collect();
            e.sort_by(f64::total_cmp);
            e.dedup();
            let cross = if top_down[b % top_down.len()] { Cross::Down } else { Cross::Up };
            BoxBinning { edges: e, cross }
        }).collect();
        let mut reference = NeighborList::default();
        BruteForce.build(&p, &domain, skin, &mut reference);
        let mut boxed = NeighborList::default();
        let mut search = BoxedMultiGrid::new(layout);
        let stats = search.build(&p, &domain, skin, &edges, &mut boxed);
        prop_assert_eq!(id_pairs(&p, &boxed), id_pairs(&p, &reference), "{} boxes", n_boxes);
        prop_assert!(owners_have_lower_ids(&p, &boxed));
        prop_assert_eq!(stats.pairs as usize, boxed.pairs());
        // regridded: the boxes' binnings swapped round and searched from the other side (a
        // type left empty must keep nothing of the build before)
        let regridded: Vec<BoxBinning> = edges.iter().rev().map(|b| BoxBinning {
            edges: b.edges.clone(),
            cross: if b.cross == Cross::Up { Cross::Down } else { Cross::Up },
        }).collect();
        search.build(&p, &domain, skin, &regridded, &mut boxed);
        prop_assert_eq!(id_pairs(&p, &boxed), id_pairs(&p, &reference), "{} boxes, regridded", n_boxes);
    }
}
