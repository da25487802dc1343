//! The envelope model against the exact contact on the embedded default surface (whole
//! surface, periodic): the table of `docs/method.md` section 10.
//! Run: `cargo run --release -p contact-mech --example exact_default [-- LX LY]`.

use contact_mech::TyreParams;
use contact_mech::exact::{ExactParams, ExactSolver, centred_window, compare_variants};
use envelope::EnvelopeParams;
use profile_core::strip::StripVariant;
use profile_core::synth::default_surface;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let full = default_surface();
    let surface = match args[..] {
        [lx, ly] => centred_window(&full, lx, ly)?,
        _ => full,
    };
    let tyre = TyreParams::default();
    let pressures = [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6];
    let t0 = std::time::Instant::now();
    let mut solver = ExactSolver::new(
        &surface,
        ExactParams {
            e_star: tyre.e_star(),
            ..ExactParams::default()
        },
    )?;
    let exact = solver.curve(&pressures)?;
    let seconds = t0.elapsed().as_secs_f64();
    let variants = [
        StripVariant::Single,
        StripVariant::Triple,
        StripVariant::Full,
    ];
    let cmp = compare_variants(
        &surface,
        &exact,
        &variants,
        &EnvelopeParams::default(),
        &tyre,
    )?;
    println!(
        "{} x {} cells at {} mm, exact curve in {seconds:.1} s, full-contact limit {:.3e} Pa",
        exact.nx,
        exact.ny,
        exact.dx * 1e3,
        exact.full_contact_pressure.unwrap_or(f64::NAN)
    );
    println!(
        "| p (Pa) | exact approach (mm) | contact % | islands | single (mm) | triple (mm) | full (mm) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for (k, e) in exact.points.iter().enumerate() {
        print!(
            "| {:.0e} | {:.4} | {:.2} | {} |",
            e.pressure,
            e.approach * 1e3,
            e.contact_fraction * 100.0,
            e.islands
        );
        for v in &cmp {
            let p = &v.comparison.points[k];
            print!(
                " {:.4} ({:+.0} %) |",
                p.model_displacement * 1e3,
                p.relative_difference * 100.0
            );
        }
        println!();
    }
    print!("| RMS relative difference | | | |");
    for v in &cmp {
        print!(" {:.1} % |", v.comparison.rms_relative_difference * 100.0);
    }
    println!();
    Ok(())
}
