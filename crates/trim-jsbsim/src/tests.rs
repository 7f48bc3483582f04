//! The import on a small aircraft written here (not JSBSim's): every part the f16 uses —
//! wind-axis forces, a table over the elevator, a product of two functions of α, a switch on
//! α, an FCS chain from a surface, rates, mass balance with a point mass and a tank, a
//! turbine with a gear of 2 — and the refusals. The f16 itself is checked on JSBSim in
//! `trim-cli`'s tests.

use std::path::Path;

use crate::{import, ImportError, Options};

const ENGINE: &str = r#"<?xml version="1.0"?>
<turbine_engine name="mini">
  <milthrust> 10000.0 </milthrust>
  <maxthrust> 15000.0 </maxthrust>
  <augmented> 1 </augmented>
  <augmethod> 2 </augmethod>
  <function name="IdleThrust"><table>
    <independentVar lookup="row">velocities/mach</independentVar>
    <independentVar lookup="column">atmosphere/density-altitude</independentVar>
    <tableData>
          0      20000
      0.0 0.05   0.04
      1.0 0.02   0.03
    </tableData></table></function>
  <function name="MilThrust"><table>
    <independentVar lookup="row">velocities/mach</independentVar>
    <independentVar lookup="column">atmosphere/density-altitude</independentVar>
    <tableData>
          0      20000
      0.0 1.0    0.6
      1.0 1.1    0.7
    </tableData></table></function>
  <function name="AugThrust"><table>
    <independentVar lookup="row">velocities/mach</independentVar>
    <independentVar lookup="column">atmosphere/density-altitude</independentVar>
    <tableData>
          0      20000
      0.0 1.0    0.7
      1.0 1.2    0.8
    </tableData></table></function>
</turbine_engine>
"#;

const AIRCRAFT: &str = r#"<?xml version="1.0"?>
<fdm_config name="minijet" version="2.0">
 <metrics>
  <wingarea unit="FT2"> 200 </wingarea>
  <wingspan unit="FT"> 25 </wingspan>
  <chord unit="FT"> 8 </chord>
  <location name="AERORP" unit="IN"> <x> 100 </x> <y> 0 </y> <z> 0 </z> </location>
 </metrics>
 <mass_balance>
  <ixx unit="SLUG*FT2"> 5000 </ixx> <iyy unit="SLUG*FT2"> 30000 </iyy> <izz unit="SLUG*FT2"> 33000 </izz>
  <ixz unit="SLUG*FT2"> -500 </ixz>
  <emptywt unit="LBS"> 15000 </emptywt>
  <location name="CG" unit="IN"> <x> 96 </x> <y> 0 </y> <z> -4 </z> </location>
  <pointmass name="pilot"> <weight unit="LBS"> 200 </weight>
   <location unit="IN"> <x> 20 </x> <y> 0 </y> <z> 10 </z> </location> </pointmass>
 </mass_balance>
 <propulsion>
  <engine file="mini"> <thruster file="direct"> <location unit="IN"> <x> 200 </x> <y> 0 </y> <z> 0 </z> </location> </thruster> </engine>
  <tank type="FUEL"> <location unit="IN"> <x> 90 </x> <y> 0 </y> <z> 0 </z> </location>
   <capacity unit="LBS"> 3000 </capacity> <contents unit="LBS"> 1000 </contents> </tank>
 </propulsion>
 <flight_control name="fcs">
  <channel name="Roll">
   <aerosurface_scale name="fcs/aileron-control">
    <input>fcs/roll-command</input>
    <range> <min>-0.3</min> <max>0.3</max> </range>
    <output>fcs/aileron-pos-rad</output>
   </aerosurface_scale>
   <pure_gain name="fcs/flap-mix">
    <input>fcs/roll-command</input>
    <gain>-0.5</gain>
    <clipto> <min>-0.6</min> <max>0.6</max> </clipto>
   </pure_gain>
   <switch name="fcs/lef-pos-rad">
    <default value="0.0"/>
    <test value="0.2"> aero/alpha-rad gt 0.1 </test>
   </switch>
  </channel>
  <channel name="Throttle">
   <pure_gain name="fcs/throttle1"> <input>fcs/throttle-cmd-norm</input> <gain>2</gain>
    <output>fcs/throttle-pos-norm</output> </pure_gain>
  </channel>
 </flight_control>
 <aerodynamics>
  <axis name="DRAG">
   <function name="aero/CD0"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <table><independentVar lookup="row">aero/alpha-rad</independentVar>
     <independentVar lookup="column">fcs/elevator-pos-rad</independentVar>
     <tableData>
             -0.3   0.0   0.3
       -0.2  0.06  0.05  0.07
        0.0  0.03  0.02  0.04
        0.4  0.20  0.18  0.22
     </tableData></table></product></function>
   <function name="aero/CDlef"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>fcs/lef-pos-rad</property>
    <table><independentVar>aero/alpha-rad</independentVar>
     <tableData> -0.2 0.01  0.0 0.0  0.4 0.05 </tableData></table></product></function>
   <function name="aero/CDflap"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>fcs/flap-mix</property><value>0.1</value></product></function>
   <function name="aero/CDgear"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>gear/gear-pos-norm</property><value>0.03</value></product></function>
  </axis>
  <axis name="SIDE">
   <function name="aero/CYb"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>aero/beta-rad</property><value>-1.0</value></product></function>
  </axis>
  <axis name="LIFT">
   <function name="aero/CL"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <table><independentVar>aero/alpha-rad</independentVar>
     <tableData> -0.2 -0.6  0.0 0.1  0.4 1.5 </tableData></table></product></function>
   <function name="aero/CLq"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property><value>4.0</value></product></function>
  </axis>
  <axis name="ROLL">
   <function name="aero/Clda"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>metrics/bw-ft</property><property>fcs/aileron-pos-rad</property><value>0.08</value></product></function>
   <function name="aero/Clp"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>metrics/bw-ft</property><property>aero/bi2vel</property><property>velocities/p-aero-rad_sec</property><value>-0.4</value></product></function>
  </axis>
  <axis name="PITCH">
   <function name="aero/Cm"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>metrics/cbarw-ft</property>
    <table><independentVar lookup="row">aero/alpha-rad</independentVar>
     <independentVar lookup="column">fcs/elevator-pos-rad</independentVar>
     <tableData>
             -0.3   0.0   0.3
       -0.2  0.30  0.05 -0.20
        0.0  0.20 -0.02 -0.30
        0.4  0.00 -0.30 -0.60
     </tableData></table></product></function>
  </axis>
  <axis name="YAW">
   <function name="aero/Cnb"><product><property>aero/qbar-psf</property><property>metrics/Sw-sqft</property>
    <property>metrics/bw-ft</property><property>aero/beta-rad</property>
    <table><independentVar>velocities/mach</independentVar>
     <tableData> 0.2 0.10  0.9 0.14 </tableData></table></product></function>
  </axis>
 </aerodynamics>
</fdm_config>
"#;

/// A JSBSim root with the aircraft (text `xml`) and the engine.
fn root(xml: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let ac = dir.path().join("aircraft/minijet");
    std::fs::create_dir_all(&ac).unwrap();
    std::fs::create_dir_all(dir.path().join("engine")).unwrap();
    std::fs::write(ac.join("minijet.xml"), xml).unwrap();
    std::fs::write(dir.path().join("engine/mini.xml"), ENGINE).unwrap();
    dir
}

fn run(dir: &Path, opts: &Options) -> Result<crate::Imported, ImportError> {
    import(&dir.join("aircraft/minijet/minijet.xml"), opts)
}

#[test]
fn the_mini_jet_is_imported_exactly() {
    let dir = root(AIRCRAFT);
    let i = run(dir.path(), &Options::default()).unwrap();
    let r = &i.report;
    // Exact: every function reproduced to rounding at 2 000 random states.
    assert!(r.check.error < 1e-12, "{}", r.check.error);
    assert_eq!(r.functions.len(), 11);
    // Mass: 15 000 + 200 + 1 000 lbf; CG by moments.
    assert_eq!(r.weight_lbs, 16_200.0);
    let cgx = (15_000.0 * 96.0 + 200.0 * 20.0 + 1_000.0 * 90.0) / 16_200.0;
    assert!((r.cg_in[0] - cgx).abs() < 1e-12);
    // The surfaces: the aileron and the FCS node it is an image of (δa / 0.3), the elevator.
    let s: Vec<(&str, f64)> = r
        .surfaces
        .iter()
        .map(|s| (s.property.as_str(), s.factor))
        .collect();
    assert!(s.contains(&("fcs/aileron-pos-rad", 1.0)), "{s:?}");
    assert!(
        s.iter()
            .any(|(p, k)| *p == "fcs/roll-command" && (k - 1.0 / 0.3).abs() < 1e-12),
        "{s:?}"
    );
    assert!(r.scheduled.contains(&"fcs/lef-pos-rad".to_string()));
    assert!(r.frozen.contains(&("gear/gear-pos-norm".to_string(), 0.0)));
    // The switch at α = 0.1 is a jump of the model.
    assert_eq!(r.ramps.len(), 1);
    let ac = &i.aircraft;
    assert!(ac.on_jump(0.1, 0.0, 0.3) && !ac.on_jump(0.1001, 0.0, 0.3));
    // Elevator cells: two (−0.3…0, 0…0.3).
    assert_eq!(ac.cell_count(), 2);
    // The engine: thrust at military power, Mach 0.5, sea level, one engine (N).
    let e = ac.engine.as_ref().unwrap();
    let lbf = 4.448_221_615_260_5;
    let (i0, l0) = (0.035, 1.05);
    let mil = 10_000.0 * i0 + (10_000.0 - 10_000.0 * i0) * l0;
    let t = e.thrust_at_power(1.0, 0.5, 0.0);
    assert!((t - mil * lbf).abs() < 1e-6 * t, "{t} vs {}", mil * lbf);
    // The throttle for that thrust: gear 2, so military is command 0.5; halfway to it in
    // N2norm² is command √0.5 / 2.
    let set = e.throttle_for(mil * lbf, 0.5, 0.0).unwrap();
    assert!((set.throttle - 0.5).abs() < 1e-9, "{}", set.throttle);
    let half = 0.5 * (10_000.0 * i0 * lbf + mil * lbf);
    let set = e.throttle_for(half, 0.5, 0.0).unwrap();
    assert!(
        (set.throttle - 0.5f64.sqrt() / 2.0).abs() < 1e-9,
        "{}",
        set.throttle
    );
    // The thrust line 4 in above the CG: a nose-down moment per unit thrust.
    let c = ac.coeffs_in_cell(0.05, 0.0, 0.3, 1).unwrap();
    assert!(c.cth[(1, 0)] < 0.0, "{}", c.cth[(1, 0)]);
}

#[test]
fn refusals_name_the_part_and_why() {
    let cases = [
        // A product of two deflections.
        (
            "<property>fcs/flap-mix</property><value>0.1</value>",
            "<property>fcs/elevator-pos-rad</property><property>fcs/aileron-pos-rad</property><value>0.1</value>",
            "product of deflections",
        ),
        // α̇.
        ("<property>aero/ci2vel</property><property>velocities/q-aero-rad_sec</property>", "<property>aero/ci2vel</property><property>aero/alphadot-rad_sec</property>", "aero/alphadot-rad_sec"),
        // A flight-state quantity the import does not know.
        ("<property>gear/gear-pos-norm</property>", "<property>aero/Re</property>", "aero/Re"),
        // A propeller.
        ("<thruster file=\"direct\">", "<thruster file=\"prop\">", "direct thruster"),
        // A bend in the aileron that moves with α (|δa + α|): no breakpoint holds it, and the
        // comparison with the functions finds it.
        (
            "<property>fcs/flap-mix</property><value>0.1</value>",
            "<abs><sum><property>fcs/aileron-pos-rad</property><property>aero/alpha-rad</property></sum></abs><value>0.1</value>",
            "differs from the functions",
        ),
    ];
    for (from, to, want) in cases {
        assert!(AIRCRAFT.contains(from), "{from}");
        let dir = root(&AIRCRAFT.replacen(from, to, 1));
        let e = run(dir.path(), &Options::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(want) && e.contains("minijet.xml"), "{want}: {e}");
    }
    // The square of one deflection is taken (C^{fhh}), its tables checked on the functions.
    let dir = root(&AIRCRAFT.replacen(
        "<property>fcs/flap-mix</property><value>0.1</value>",
        "<property>fcs/elevator-pos-rad</property><property>fcs/elevator-pos-rad</property><value>0.1</value>",
        1,
    ));
    let imported = run(dir.path(), &Options::default()).unwrap();
    assert!(imported.aircraft.has_quadratic_terms());
    // `--set` freezes what would be refused.
    let dir = root(&AIRCRAFT.replacen(
        "<property>gear/gear-pos-norm</property>",
        "<property>aero/Re</property>",
        1,
    ));
    let mut opts = Options::default();
    opts.set.insert("aero/Re".into(), 0.0);
    assert!(run(dir.path(), &opts).is_ok());
}

/// The import written as a model file (format 2) reads back to the same model: coefficients
/// with their partials at random states on every cell, thrust and throttle, jumps, ranges.
#[test]
fn the_model_file_written_reads_back_the_same() {
    let dir = root(AIRCRAFT);
    let ac = run(dir.path(), &Options::default()).unwrap().aircraft;
    let text = trim_model::write_model(&ac, "# test\n").unwrap();
    let back = trim_model::parse_model(&text, "written.toml").unwrap();
    assert_eq!(back.cell_count(), ac.cell_count());
    assert_eq!(back.cg_m, ac.cg_m);
    assert_eq!(back.mass.inertia_kgm2, ac.mass.inertia_kgm2);
    let mut x = 0.123_f64;
    let mut next = || {
        x = (x * 9301.0 + 49297.0) % 233280.0;
        x / 233280.0
    };
    for _ in 0..500 {
        let (a, b, m) = (next() * 1.6 - 0.5, next() * 0.8 - 0.4, next() * 1.2);
        for cell in 0..ac.cell_count() {
            let p = ac.coeffs_with_partials(a, b, m, cell).unwrap();
            let q = back.coeffs_with_partials(a, b, m, cell).unwrap();
            for k in 0..4 {
                let (d, _) = p[k].max_difference(&q[k]);
                assert!(d < 1e-12, "α {a} β {b} M {m} cell {cell} part {k}: {d}");
            }
        }
        assert_eq!(ac.on_jump(a, b, m), back.on_jump(a, b, m));
        let (e, f) = (ac.engine.as_ref().unwrap(), back.engine.as_ref().unwrap());
        let t = e.thrust_at_power(2.0 * next(), m, 3000.0 * next());
        let (s1, s2) = (e.throttle_for(t, m, 1000.0), f.throttle_for(t, m, 1000.0));
        assert_eq!(s1.map(|s| s.throttle), s2.map(|s| s.throttle));
    }
    assert!(back.on_jump(0.1, 0.0, 0.3));
    let far = [2.0, 0.9, 0.9, 3.0, 20_000.0, 0.5, 0.5];
    let (r1, r2) = (
        trim_model::TableRanges::of(&ac).details(&far),
        trim_model::TableRanges::of(&back).details(&far),
    );
    assert!(!r1.is_empty());
    assert_eq!(format!("{r1:?}"), format!("{r2:?}"));
    assert_eq!(
        ac.tabular().unwrap().axis_range(0),
        back.tabular().unwrap().axis_range(0)
    );
}

/// A clip that bends within the aileron's range (at δa = ±0.24 rad of ±0.3) divides the
/// aileron into cells at the bends: exact, with the elevator's two cells times three.
#[test]
fn a_clip_within_the_range_makes_aileron_cells() {
    let dir = root(&AIRCRAFT.replacen(
        "<min>-0.6</min> <max>0.6</max>",
        "<min>-0.4</min> <max>0.4</max>",
        1,
    ));
    let i = run(dir.path(), &Options::default()).unwrap();
    assert!(i.report.check.error < 1e-12, "{:?}", i.report.check);
    let ac = &i.aircraft;
    assert_eq!(ac.cell_controls(), vec![1, 2]);
    assert_eq!(ac.cell_count(), 6);
    let lows: Vec<f64> = (0..3).map(|c| ac.cell_ranges(c, 0.5)[0].0).collect();
    assert!(
        (lows[1] + 0.24).abs() < 1e-12 && (lows[2] - 0.24).abs() < 1e-12,
        "{lows:?}"
    );
    assert!(ac.tabular().unwrap().schedule(1).is_none());
}

/// The mini jet with its flap mix read through a speed compensation over Mach (a
/// scheduled_gain, g = 1 at Mach 0 to 0.4 at Mach 1) and clipped within the range: the clip
/// bends at x = δa·g(M) = ±0.24, so at a δa that moves with Mach. The aileron's axis reads
/// δa·g(M): exact, its cells at ±0.24 / g(M), and the model file carries the schedule.
#[test]
fn a_scheduled_aileron_is_exact_and_its_cells_move_with_mach() {
    let text = AIRCRAFT
        .replacen(
            "   <pure_gain name=\"fcs/flap-mix\">\n    <input>fcs/roll-command</input>",
            "   <scheduled_gain name=\"fcs/roll-compensated\">\n    <input>fcs/roll-command</input>\n    <table><independentVar>velocities/mach</independentVar>\n     <tableData> 0.0 1.0  1.0 0.4 </tableData></table>\n   </scheduled_gain>\n   <pure_gain name=\"fcs/flap-mix\">\n    <input>fcs/roll-compensated</input>",
            1,
        )
        .replacen("<min>-0.6</min> <max>0.6</max>", "<min>-0.4</min> <max>0.4</max>", 1);
    assert!(text.contains("roll-compensated"));
    let dir = root(&text);
    let i = run(dir.path(), &Options::default()).unwrap();
    assert!(i.report.check.error < 1e-12, "{:?}", i.report.check);
    let ac = &i.aircraft;
    let t = ac.tabular().unwrap();
    let s = t.schedule(1).expect("the aileron reads δa·g(M)");
    assert_eq!((s.mach(), s.gain()), (&[0.0, 1.0][..], &[1.0, 0.4][..]));
    assert!(ac.is_mach_dependent());
    assert_eq!(ac.cell_count(), 6);
    for (mach, g) in [(0.0, 1.0), (0.25, 0.85), (0.5, 0.7)] {
        let upper = ac.cell_ranges(2, mach)[0].0;
        assert!((upper - 0.24 / g).abs() < 1e-12, "Mach {mach}: {upper}");
        // The cell of a deflection just beyond the bend, and just before it.
        assert_eq!(ac.cell_of([0.24 / g + 1e-9, 0.1, 0.0], mach) % 3, 2);
        assert_eq!(ac.cell_of([0.24 / g - 1e-9, 0.1, 0.0], mach) % 3, 1);
    }
    // The model file round-trips the schedule and the cells.
    let back =
        trim_model::parse_model(&trim_model::write_model(ac, "# t\n").unwrap(), "w.toml").unwrap();
    assert_eq!(back.tabular().unwrap().schedule(1), Some(s));
    for cell in 0..6 {
        for m in [0.1, 0.45, 0.9, 1.3] {
            assert_eq!(ac.cell_ranges(cell, m), back.cell_ranges(cell, m));
            let p = ac.coeffs_with_partials(0.1, 0.05, m, cell).unwrap();
            let q = back.coeffs_with_partials(0.1, 0.05, m, cell).unwrap();
            for k in 0..4 {
                assert!(
                    p[k].max_difference(&q[k]).0 < 1e-12,
                    "cell {cell} M {m} part {k}"
                );
            }
        }
    }
}
