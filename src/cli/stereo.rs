//! `pileseg stereo`: semi-global matching of a rectified PNG pair into a PFM disparity map.

use super::Global;
use pileseg::stereo::{pfm, sgm};
use std::path::PathBuf;

/// Arguments of `pileseg stereo`.
#[derive(clap::Args)]
pub struct StereoArgs {
    /// Left (reference) image, PNG of any bit depth (converted to grey).
    #[arg(long)]
    left: PathBuf,
    /// Right image, same size.
    #[arg(long)]
    right: PathBuf,
    /// Number of disparities searched.
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=4096))]
    num_disp: u32,
    /// Smallest disparity searched, pixels.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    min_disp: i32,
    /// Output disparity map, PFM (Middlebury convention), `inf` where invalid.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &StereoArgs, global: &Global) -> pileseg::Result<()> {
    let (left, right) =
        rayon::join(|| pileseg::io::read_gray8(&args.left), || pileseg::io::read_gray8(&args.right));
    let (left, right) = (left?, right?);
    if left.size() != right.size() {
        return Err(pileseg::Error::invalid(
            "stereo pair",
            format!(
                "{} is {}x{} but {} is {}x{}",
                args.left.display(),
                left.width,
                left.height,
                args.right.display(),
                right.width,
                right.height
            ),
        ));
    }
    let params = sgm::SgmParams::with_range(args.min_disp, args.num_disp as usize);
    let disparity = sgm::match_pair(&left, &right, &params)?;
    pfm::write_pfm(&args.out, &disparity)?;
    if !global.quiet {
        let valid = disparity.data.iter().filter(|d| d.is_finite()).count();
        println!(
            "{}: {}x{} disparities, {:.1}% valid",
            args.out.display(),
            disparity.width,
            disparity.height,
            100.0 * valid as f64 / disparity.data.len().max(1) as f64
        );
    }
    Ok(())
}
