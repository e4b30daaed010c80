//! The checkpoint's scene fingerprint covers every setting that changes results and nothing
//! else: a checkpoint is refused for another scene, never for a renamed one or another search.

use polydem::scene::{Overrides, Scene};

/// Every kind of setting the fingerprint covers: walls, a pair override, a rotating wall
/// species, an inline particle list and a gas with inlet and outlet.
const BASE: &str = r#"
name = "fingerprint"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.02]
periodic = [true, false, false]

[contact]
model = "spring-history"
kn = 1000.0
restitution = 0.9
friction = 0.3
rolling_friction = 0.01
kt_ratio = 0.3
eta_t_ratio = 0.5
pairs = [{ between = ["grain", "shell"], friction = 0.2 }]

[[species]]
name = "grain"
radius = 0.0005
density = 2500.0

[[species]]
name = "shell"
radius = 0.0004
density = 2400.0
fixed = true
motion = { kind = "rotate", axis = [1.0, 0.0, 0.0], center = [0.005, 0.005, 0.01], omega = 2.0, start = 0.0 }

[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
restitution = 0.7

[[init]]
kind = "particles"
particles = [
  { species = "grain", position = [0.002, 0.005, 0.004], velocity = [0.1, 0.0, 0.0] },
  { species = "grain", position = [0.006, 0.005, 0.004] },
  { species = "shell", position = [0.005, 0.005, 0.015] },
]

[run]
steps = 10
dt_ratio = 50
integrator = "symplectic-euler"

[neighbor]
method = "single-grid"

[output]
interval = 5

[gas]
density = 1.2
viscosity = 1.8e-5
cell_size = 2.5e-3
velocity = [0.0, 0.0, 0.0]
drag = "gidaspow"

[gas.boundary]
y_lo = "no-slip"
y_hi = "free-slip"
z_lo = { kind = "inlet", velocity = [0.0, 0.0, 0.1], ramp = 0.1 }
z_hi = { kind = "outlet", pressure = 101325.0 }
"#;

fn fingerprint(text: &str) -> u64 {
    let scene = Scene::parse(text, ".".into(), "t").unwrap_or_else(|e| panic!("{e}"));
    scene.build(&Overrides::default()).unwrap_or_else(|e| panic!("{e}")).sim.fingerprint()
}

/// `BASE` with `from` replaced by `to` (which must be there).
fn with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "`{from}` is not in the scene");
    BASE.replacen(from, to, 1)
}

#[test]
fn fingerprint_changes_with_every_physics_setting_only() {
    let base = fingerprint(BASE);
    assert_eq!(fingerprint(BASE), base, "the same scene twice");
    let physics = [
        ("dt_ratio = 50", "dt_ratio = 60"),
        ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -9.8]"),
        ("integrator = \"symplectic-euler\"", "integrator = \"velocity-verlet\""),
        ("model = \"spring-history\"", "model = \"mfix-exa\""),
        ("model = \"spring-history\"", "model = \"spring-history\"\ntorque_arms = \"mfix-exa-swapped\""),
        ("model = \"spring-history\"", "model = \"spring-history\"\ntiming = \"sampled\""),
        ("kn = 1000.0", "kn = 1100.0"),
        ("restitution = 0.9", "restitution = 0.8"),
        ("friction = 0.3", "friction = 0.4"),
        ("rolling_friction = 0.01", "rolling_friction = 0.02"),
        ("kt_ratio = 0.3", "kt_ratio = 0.35"),
        ("eta_t_ratio = 0.5", "eta_t_ratio = 0.4"),
        ("friction = 0.2 }", "friction = 0.25 }"),
        ("hi = [0.01, 0.01, 0.02]", "hi = [0.01, 0.01, 0.021]"),
        ("point = [0.0, 0.0, 0.0]", "point = [0.0, 0.0, 0.001]"),
        ("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.6, 0.8]"),
        ("restitution = 0.7", "restitution = 0.6"),
        ("radius = 0.0005", "radius = 0.00051"),
        ("density = 2500.0", "density = 2600.0"),
        ("position = [0.002, 0.005, 0.004]", "position = [0.0021, 0.005, 0.004]"),
        ("velocity = [0.1, 0.0, 0.0]", "velocity = [0.2, 0.0, 0.0]"),
        ("omega = 2.0", "omega = 3.0"),
        ("start = 0.0", "start = 0.1"),
        (
            "kind = \"rotate\", axis = [1.0, 0.0, 0.0], center = [0.005, 0.005, 0.01], omega = 2.0, start = 0.0",
            "kind = \"translate\", velocity = [0.1, 0.0, 0.0], start = 0.0",
        ),
        ("density = 1.2", "density = 1.3"),
        ("viscosity = 1.8e-5", "viscosity = 1.9e-5"),
        ("cell_size = 2.5e-3", "cell_size = 2.0e-3"),
        ("drag = \"gidaspow\"", "drag = \"gidaspow\"\ncfl = 0.5"),
        ("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 0.0, 0.01]"),
        ("drag = \"gidaspow\"", "drag = \"wen-yu\""),
        ("y_hi = \"free-slip\"", "y_hi = \"no-slip\""),
        ("velocity = [0.0, 0.0, 0.1], ramp = 0.1", "velocity = [0.0, 0.0, 0.2], ramp = 0.1"),
        ("ramp = 0.1", "ramp = 0.2"),
        ("pressure = 101325.0", "pressure = 101000.0"),
    ];
    for (from, to) in physics {
        assert_ne!(fingerprint(&with(from, to)), base, "`{from}` → `{to}` must change the fingerprint");
    }
    let walled = with("periodic = [true, false, false]", "periodic = [false, false, false]").replacen(
        "[gas.boundary]\n",
        "[gas.boundary]\nx_lo = \"no-slip\"\nx_hi = \"no-slip\"\n",
        1,
    );
    assert_ne!(fingerprint(&walled), base, "a periodic axis walled");
    let speed_and_output = [
        ("name = \"fingerprint\"", "name = \"renamed\""),
        ("name = \"floor\"", "name = \"bottom\""),
        ("steps = 10", "steps = 20"),
        ("method = \"single-grid\"", "method = \"multi-grid\""),
        ("method = \"single-grid\"", "method = \"brute-force\"\nskin = 1.0e-4"),
        ("method = \"single-grid\"", "method = \"single-grid\"\nrebuild = \"every\"\nevery = 3"),
        ("dt_ratio = 50", "dt_ratio = 50\nmax_overlap = 0.3\nenergy_every = 4"),
        ("interval = 5", "interval = 2\nvtk = false\ncsv = false\ncheckpoint_interval = 3"),
    ];
    for (from, to) in speed_and_output {
        assert_eq!(fingerprint(&with(from, to)), base, "`{from}` → `{to}` must keep the fingerprint");
    }
}
