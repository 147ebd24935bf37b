//! The trained weights shipped in `scenarios/` (the README's Table 4 rows): each loads over
//! Exp. 3 and flies, through the same libraries as `quadloop sim`, to exactly the f_o its file
//! states, so the table and the files cannot drift apart from the code.

use scenario::weights::WeightsFile;
use sim::scenarios::built_in;
use std::path::Path;

#[test]
fn the_shipped_exp3_weights_reproduce_the_figures_they_state() {
    for name in ["exp3-weights.toml", "exp3-weights-adaptive.toml"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios")
            .join(name);
        let file = WeightsFile::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(file.scenario, "exp3");
        let mut s = built_in("exp3").unwrap().unwrap();
        file.apply(&mut s, name).unwrap();
        s.gains = file.gains;
        s.duration = file.duration;
        let r = sim::evaluate(&s);
        assert_eq!(
            r.metrics.f_o.to_bits(),
            file.figures.best.f_o.to_bits(),
            "{name}: f_o {} but the file says {}",
            r.metrics.f_o,
            file.figures.best.f_o
        );
        assert!(file.figures.best.f_o < file.figures.start.f_o, "{name}");
    }
}
