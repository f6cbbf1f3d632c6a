//! `eval model` scoring: the seed protocols parse and bad ones are clear errors; a report
//! counts every graspable instance once and its scores lie in [0, 1].

use pileseg::model::synthetic::box_piles;
use pileseg::model::{Evaluation, FcnDol, FcnDolConfig, SeedProtocol, Segmenter};

#[test]
fn seed_protocols_parse() {
    assert_eq!("centroid".parse::<SeedProtocol>().unwrap(), SeedProtocol::Centroid);
    assert_eq!("grid:16".parse::<SeedProtocol>().unwrap(), SeedProtocol::Grid(16));
    for bad in ["grid:0", "grid:", "grid:x", "centre"] {
        let err = bad.parse::<SeedProtocol>().unwrap_err().to_string();
        assert!(err.contains("--seeds") && err.contains(bad), "{err}");
    }
}

#[test]
fn report_counts_graspable_instances_and_stays_in_range() {
    let config = FcnDolConfig::tiny();
    let scenes = box_piles(3, 40, &config).unwrap();
    let mut seg = Segmenter::new(FcnDol::new(&config, 2).unwrap());
    for seeds in [SeedProtocol::Centroid, SeedProtocol::Grid(8)] {
        let mut evaluation = Evaluation::default();
        for s in &scenes {
            evaluation.add_scene(&mut seg, s, seeds).unwrap();
        }
        let r = evaluation.finish().unwrap();
        let graspable: usize = scenes.iter().map(|s| s.graspable.len()).sum();
        assert_eq!(r.instances.gt_instances, graspable);
        assert!(r.instances.matched <= graspable);
        for v in [r.instances.avg_best_iou, r.instances.boundary_precision, r.contours.ods.f, r.contours.ap] {
            assert!((0.0..=1.0).contains(&v), "{r:?}");
        }
        assert!(r.seconds_per_click > 0.0);
    }
    assert!(Evaluation::default().finish().is_err());
}
