//! `stickyfeet speed`: each type's solo speed and heading.

use sticky_feet::base::error::{Error, Result};
use sticky_feet::body::creature::CreatureDesc;
use sticky_feet::io::checkpoint::Checkpoint;

/// `--per-creature`: one row per creature of an original file or a checkpoint.
fn creatures(path: &std::path::Path, original: bool, steps: u64) -> Result<()> {
    use sticky_feet::base::physics::Physics;
    let (physics, rows): (Physics, Vec<(u64, String, CreatureDesc)>) = if original {
        let text = sticky_feet::base::input::read_text(path, "read the creature file")?;
        let file = sticky_feet::io::original::OriginalFile::parse_with(&text, path, true)?;
        let rows = file
            .bodies()
            .map(|(c, body)| {
                (
                    c.species.max(0) as u64,
                    format!("s{}-i{}", c.species, c.individual),
                    body,
                )
            })
            .collect();
        (Physics::default(), rows)
    } else {
        let cp = Checkpoint::load(path)?;
        let s = &cp.scenario;
        let rows = cp
            .creatures
            .iter()
            .map(|c| {
                let name = cp.types.get(&c.species).map_or("?", |t| t.name.as_str());
                (
                    u64::from(c.species),
                    format!("{name}-i{}", c.id),
                    c.describe(&s.physics, &s.world),
                )
            })
            .collect();
        (s.physics, rows)
    };
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "type\tcreature\tpoints\tsegments\tspeed\tpace\theading\tsensor_turn"
    );
    for (species, name, d) in rows {
        let row = measured(&d, physics, steps).map_err(|e| unstable(path, &name, e))?;
        let line = writeln!(out, "{species}\t{name}\t{row}");
        if line.is_err() {
            break;
        }
    }
    Ok(())
}

/// The columns both listings end with: `points segments speed pace heading sensor_turn`.
/// A body its integrator cannot step (`run` refuses it): an error naming the file and the body,
/// not a row of NaN.
fn unstable(path: &std::path::Path, name: &str, report: String) -> Error {
    Error::Unstable {
        file: path.to_path_buf(),
        report: format!("{name}: {report}"),
    }
}

fn measured(
    d: &CreatureDesc,
    physics: sticky_feet::base::physics::Physics,
    steps: u64,
) -> std::result::Result<String, String> {
    use sticky_feet::sim::measure::{sensor_turn, solo_motion_checked, solo_preflight};
    if let Some(u) = solo_preflight(d, physics) {
        return Err(u.to_string());
    }
    let motion = solo_motion_checked(d, physics, steps).map_err(|(_, report)| report)?;
    let turn = sensor_turn(d, physics, 300);
    Ok(format!(
        "{}\t{}\t{:.3}\t{:.3}\t{}\t{}",
        d.points.len(),
        d.segments.len(),
        motion.speed,
        motion.pace,
        motion
            .heading_degrees
            .map_or(String::new(), |h| format!("{h:.1}")),
        turn.map_or(String::new(), |x| format!("{x:.1}")),
    ))
}

pub fn speed(path: &std::path::Path, steps: u64, top: usize, per_creature: bool) -> Result<()> {
    use sticky_feet::base::physics::Physics;
    use sticky_feet::evolution::species::TypeInfo;

    if steps < 2 {
        return Err(Error::Usage(format!(
            "--steps {steps}: a speed is measured over the second half of the steps; give at least 2 (default 2000)"
        )));
    }
    // A lone creature file has no count alive: its column is left blank.
    if !path.is_dir() {
        sticky_feet::base::input::check_regular(path)?;
    }
    let mut counted = true;
    if per_creature {
        let is_original = !path.is_dir()
            && std::fs::read_to_string(path)
                .is_ok_and(|t| sticky_feet::io::original::OriginalFile::recognise(&t));
        let is_checkpoint = !path.is_dir() && path.extension().is_some_and(|x| x == "json");
        if !(is_original || is_checkpoint) {
            return Err(Error::Usage(format!(
                "{}: --per-creature lists the creatures of an original program's file or of a checkpoint; a run folder or a creature file holds types, not creatures (give one of its checkpoints)",
                path.display()
            )));
        }
        return creatures(path, is_original, steps);
    }
    let (physics, types): (Physics, Vec<(u32, TypeInfo)>) = if path.is_dir() {
        let summary_path = path.join("summary.json");
        let text = sticky_feet::base::input::read_text(&summary_path, "read the run's summary")?;
        #[derive(serde::Deserialize)]
        struct Head {
            physics: Physics,
        }
        let head: Head = serde_json::from_str(&text).map_err(|e| {
            Error::input(&summary_path, Some((e.line(), e.column())), e.to_string())
        })?;
        (
            head.physics,
            sticky_feet::sim::run::load_types(path)?
                .into_iter()
                .collect(),
        )
    } else if let Ok(text) = std::fs::read_to_string(path)
        && sticky_feet::io::original::OriginalFile::recognise(&text)
    {
        // An original creature file: one row per species (its first individual), `alive` its
        // number of individuals. Mouths on hearts are dropped (they do not move a body).
        let file = sticky_feet::io::original::OriginalFile::parse_with(&text, path, true)?;
        let mut types: Vec<(u32, TypeInfo)> = Vec::new();
        for (c, body) in file.bodies() {
            let species = c.species.max(0) as u32;
            match types.iter_mut().find(|(s, _)| *s == species) {
                Some((_, t)) => t.alive += 1,
                None => types.push((
                    species,
                    TypeInfo {
                        name: format!("s{species}"),
                        parent: Some(species),
                        description: Some(body),
                        mutations: Vec::new(),
                        first_step: 0,
                        extinct_step: None,
                        alive: 1,
                        peak: 1,
                        born: 1,
                        captures: 0,
                    },
                )),
            }
        }
        (Physics::default(), types)
    } else if path.extension().is_some_and(|x| x == "json") {
        let cp = Checkpoint::load(path)?;
        let types = cp.types.into_iter().collect();
        (cp.scenario.physics, types)
    } else {
        let desc = CreatureDesc::load(path)?;
        let info = TypeInfo {
            name: desc.name.clone(),
            parent: None,
            description: Some(desc),
            mutations: Vec::new(),
            first_step: 0,
            extinct_step: None,
            alive: 0,
            peak: 0,
            born: 0,
            captures: 0,
        };
        counted = false;
        (Physics::default(), vec![(0, info)])
    };
    let mut chosen: Vec<&(u32, TypeInfo)> = types.iter().filter(|(_, t)| t.alive > 0).collect();
    chosen.sort_by(|a, b| b.1.alive.cmp(&a.1.alive).then(a.0.cmp(&b.0)));
    chosen.truncate(top);
    for founder in types.iter().filter(|(_, t)| t.parent.is_none()) {
        if !chosen.iter().any(|c| c.0 == founder.0) {
            chosen.push(founder);
        }
    }
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    // A closed pipe (`| head`) ends the listing quietly.
    let _ = writeln!(
        out,
        "type\tname\talive\tpoints\tsegments\tspeed\tpace\theading\tsensor_turn"
    );
    for (index, t) in chosen {
        // Every type alive at a run's end, and every founder, has its body kept.
        let Some(d) = &t.description else {
            continue;
        };
        let row = measured(d, physics, steps).map_err(|e| unstable(path, &t.name, e))?;
        let line = writeln!(
            out,
            "{index}\t{}\t{}\t{row}",
            t.name,
            if counted {
                t.alive.to_string()
            } else {
                String::new()
            },
        );
        if line.is_err() {
            break;
        }
    }
    Ok(())
}
