//! `stickyfeet import` and `export`: the original program's creature files.

use std::path::PathBuf;

use sticky_feet::base::error::Result;

use crate::cli::count;

pub fn import(
    file: &std::path::Path,
    out: Option<PathBuf>,
    drop_mouth: bool,
    force: bool,
) -> Result<()> {
    use sticky_feet::io::original::{MouthOnHeart, OriginalFile};
    let text = sticky_feet::base::input::read_text(file, "read")?;
    // The scenario an import writes says `preset: Original`, which takes a mouth on the heart
    // as the original does.
    let rule = if drop_mouth {
        MouthOnHeart::Drop
    } else {
        MouthOnHeart::Keep
    };
    let original = OriginalFile::parse_as(&text, file, rule)?;
    let stem = file
        .file_stem()
        .map_or_else(|| "import".into(), |s| s.to_string_lossy().into_owned());
    let out = out.unwrap_or_else(|| PathBuf::from("imports").join(&stem));
    let summary = sticky_feet::io::import::write_import(&original, file, &out, force)?;
    for c in original.creatures.iter().filter(|c| c.dropped_mouth) {
        eprintln!(
            "note: {}:{}: creature {} (species {}) had its mouth on its heart; read without a mouth",
            file.display(),
            c.line,
            c.individual,
            c.species
        );
    }
    println!("{summary}");
    Ok(())
}

pub fn export(path: &std::path::Path, out: Option<PathBuf>) -> Result<()> {
    let (file, warning) = sticky_feet::io::import::export_original(path)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let text = file.write();
    match out {
        Some(out) => {
            sticky_feet::io::output::check_output_file(&out, &[path])?;
            sticky_feet::io::output::write_atomic(&out, text.as_bytes())?;
            println!(
                "{} in the original format; wrote {}",
                count(file.creatures.len() as u64, "creature", "creatures"),
                out.display()
            );
            Ok(())
        }
        None => {
            use std::io::Write;
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
            Ok(())
        }
    }
}
