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
    let dims: Vec<usize> = args
        .get(3)
        .map(|s| s.split('x').map(|v| v.parse().unwrap()).collect())
        .unwrap_or(vec![8, 64, 32, 32, 64]);
    let (n, c, h, wd, k) = (dims[0], dims[1], dims[2], dims[3], dims[4]);
    let x = rnd(&[n, c, h, wd]);
    let w = rnd(&[k, c, 3, 3]).scale(0.05);
    let b = rnd(&[k]);
    let up = rnd(&[n, k, h, wd]);
    let p = Conv2dParams::same3x3();
    let mut out = Tensor::zeros(&[1]);
    let mut ws = Workspace::new();
    conv2d_into(&x, &w, Some(&b), p, &mut out, &mut ws, false).unwrap();
    let mut ts = vec![];
    for _ in 0..iters {
        let t0 = Instant::now();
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
        ts.push(t0.elapsed().as_secs_f64());
    }
    ts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let fl = 2.0 * (n * c * k * 9 * h * wd) as f64;
    println!(
        "{what} {dims:?}: median {:.3} ms min {:.3} ms ({:.0} GFLOP/s at min)",
        ts[iters / 2] * 1e3,
        ts[0] * 1e3,
        fl / ts[0] / 1e9
    );
}
