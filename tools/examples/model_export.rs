//! Writes the weights of a training checkpoint (e.g. of a run still going, or killed) as a
//! plain weights file: `cargo run --release --example model_export -- CKPT OUT`.

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [ckpt, out] = &args[..] else {
        return Err(pileseg::Error::invalid("usage", "model_export CKPT OUT"));
    };
    let (model, _, state) = pileseg::model::load_checkpoint(std::path::Path::new(ckpt))?;
    model.save(out)?;
    println!(
        "{out}: epoch {} batch {} step {} of {:?}",
        state.epoch, state.batch, state.step, state.options.phase
    );
    Ok(())
}
