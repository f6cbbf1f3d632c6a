//! A small-budget ablation on synthetic box piles (the tiny config, same data, seeds and
//! steps for every variant): dual objective vs mask-only loss (λe = 0), and the translated
//! copy vs the disk click encoding. Scores with the eval module on held-out piles.
//! `cargo run --release --example model_ablation -- [EPOCHS]`

use pileseg::model::synthetic::box_piles;
use pileseg::model::{
    ClickEncoding, Evaluation, FcnDol, FcnDolConfig, Phase, SeedProtocol, Segmenter, TrainOptions, Trainer,
};

fn main() -> pileseg::Result<()> {
    let epochs = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(6);
    println!("| variant | avg best IoU | boundary precision | matched / GT | contour ODS F |");
    println!("| --- | --- | --- | --- | --- |");
    for (name, phase, click, lambda_contour) in [
        ("dual λe = 10, translated copy", Phase::Dual, ClickEncoding::Translated, 10.0),
        ("dual λe = 1, translated copy", Phase::Dual, ClickEncoding::Translated, 1.0),
        ("mask only (λe = 0), translated copy", Phase::Mask, ClickEncoding::Translated, 10.0),
        ("dual λe = 10, disk channel", Phase::Dual, ClickEncoding::Disk, 10.0),
        ("mask only (λe = 0), disk channel", Phase::Mask, ClickEncoding::Disk, 10.0),
    ] {
        let config = FcnDolConfig { click, ..FcnDolConfig::tiny() };
        let train = box_piles(16, 100, &config)?;
        let test = box_piles(8, 9000, &config)?;
        let options = TrainOptions {
            phase,
            epochs,
            lambda_contour,
            lr: 1e-2,
            batch: 4,
            seed: 7,
            checkpoint_every: 0,
            ..TrainOptions::default()
        };
        let mut trainer = Trainer::new(FcnDol::new(&config, 1)?, options)?;
        trainer.run(&train, &[], &mut |_| {})?;
        let mut seg = Segmenter::new(trainer.model.clone());
        seg.set_threshold(0.5).unwrap();
        let mut evaluation = Evaluation::default();
        for scene in &test {
            evaluation.add_scene(&mut seg, scene, SeedProtocol::Centroid)?;
        }
        let r = evaluation.finish()?;
        println!(
            "| {name} | {:.3} | {:.3} | {} / {} | {:.3} |",
            r.instances.avg_best_iou,
            r.instances.boundary_precision,
            r.instances.matched,
            r.instances.gt_instances,
            r.contours.ods.f
        );
    }
    Ok(())
}
