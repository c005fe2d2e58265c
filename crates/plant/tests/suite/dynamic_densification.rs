//! Shima-Oyane scaling and the densification through a pass against the specification's figures.

use cefas_plant::dynamic::densification::Porous;
use cefas_plant::dynamic::params::PorousParams;

#[test]
fn shima_oyane_factor_and_exit_density() {
    let p = Porous::new(&PorousParams::default());
    let expect = [(0.6, 0.25), (0.7, 0.37), (0.8, 0.54), (0.9, 0.75), (1.0, 1.0)];
    for (rho, f) in expect {
        let v = p.shima_oyane_factor(rho);
        println!("f_SO({rho}) = {v:.4}");
        assert!((v - f).abs() < 0.01, "{rho}: {v}");
    }
    let r5 = p.exit_density(0.6, (0.05f64 / 0.045).ln());
    let r15 = p.exit_density(0.6, (0.05f64 / 0.035).ln());
    println!("rho_f(0.6, 5 mm of 50) = {r5:.4}, 15 mm: {r15:.4}");
    assert!((r5 - 0.649).abs() < 0.002);
    assert!((r15 - 0.765).abs() < 0.005);
    assert_eq!(p.exit_density(1.0, 0.2), 1.0);
}
