use pileseg::tensor::*;
use std::time::Instant;
fn rnd(shape: &[usize]) -> Tensor {
    let n: usize = shape.iter().product();
    Tensor::from_vec(shape, (0..n).map(|i| ((i * 7919 % 1000) as f32) / 1000.0 - 0.5).collect()).unwrap()
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map(String::as_str).unwrap_or("fwd");
    let iters: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    let x = rnd(&[8, 64, 32, 32]);
    let w = rnd(&[64, 64, 3, 3]).scale(0.05);
    let b = rnd(&[64]);
    let up = rnd(&[8, 64, 32, 32]);
    let p = Conv2dParams::same3x3();
    let mut out = Tensor::zeros(&[1]);
    let mut ws = Workspace::new();
    let t0 = Instant::now();
    for _ in 0..iters {
        match what {
            "fwd" => conv2d_into(&x, &w, Some(&b), p, &mut out, &mut ws, false).unwrap(),
            "bwd" => {
                conv2d_backward(&x, &w, &up, p, true, true).unwrap();
            }
            "bwdw" => {
                conv2d_backward(&x, &w, &up, p, false, true).unwrap();
            }
            _ => panic!(),
        }
    }
    println!("{what}: {:.3} ms wall/iter", t0.elapsed().as_secs_f64() * 1e3 / iters as f64);
}
