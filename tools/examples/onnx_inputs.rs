//! Writes the network inputs the segmenter builds for one most-interior click per
//! graspable instance, and this crate's logits for them, so that `tools/onnx_compare.py`
//! can run an exported model (`pileseg export onnx`) on the same inputs and compare.
//!
//! `cargo run --release --example onnx_inputs -- MODEL.safetensors DATASET SCENES OUT_DIR`
//!
//! Each click `K` gives `OUT_DIR/K.input.f32` and `OUT_DIR/K.logits.f32` (raw little-endian
//! float32) and a line `K N C H W` in `OUT_DIR/shapes.txt`.

use pileseg::data::folder::scene_dirs;
use pileseg::data::read_scene;
use pileseg::model::{FcnDol, NetworkBuffers, Segmenter, TrainScene};
use std::fmt::Write as _;
use std::path::Path;

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, data, scenes, out] = &args[..] else {
        return Err(pileseg::Error::invalid("usage", "onnx_inputs MODEL DATASET SCENES OUT_DIR"));
    };
    let scenes: usize = scenes.parse().map_err(|_| pileseg::Error::invalid("SCENES", scenes.clone()))?;
    let out = Path::new(out);
    std::fs::create_dir_all(out).map_err(|e| pileseg::Error::io(out, e))?;
    let model = FcnDol::load(model)?;
    let mut seg = Segmenter::new(model.clone());
    let mut buffers = NetworkBuffers::default();
    let (mut shapes, mut k) = (String::new(), 0usize);
    for dir in scene_dirs(Path::new(data))?.iter().take(scenes) {
        let scene = TrainScene::at_input_size(&read_scene(dir)?);
        seg.set_camera(scene.intrinsics)?;
        for (_, click) in scene.interior_clicks() {
            seg.run(&scene.depth, click)?;
            let input = seg.network_input();
            let logits = model.infer(input, &mut buffers)?;
            pileseg::io::write_atomic(out.join(format!("{k}.input.f32")), &f32_bytes(input.data()))?;
            pileseg::io::write_atomic(out.join(format!("{k}.logits.f32")), &f32_bytes(logits.data()))?;
            let s = input.shape();
            writeln!(shapes, "{k} {} {} {} {}", s[0], s[1], s[2], s[3]).expect("string");
            k += 1;
        }
    }
    pileseg::io::write_atomic(out.join("shapes.txt"), shapes.as_bytes())?;
    println!("{k} clicks written to {}", out.display());
    Ok(())
}
