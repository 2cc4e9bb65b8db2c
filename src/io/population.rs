//! A scenario with its creature files read and checked: the population a world is founded
//! with, read from creature files, original-format files, a run's `types.ron` or a checkpoint.

use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::body::creature::CreatureDesc;
use crate::evolution::placement::Placement;
use crate::io::original::OriginalFile;
use crate::io::scenario::{Rule, Scenario, WorldSize, check_fits};

/// A scenario with its creature files read and checked.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    pub path: PathBuf,
    pub scenario: Scenario,
    /// What to place, in order: one group per population entry, or per creature of an
    /// original-format file.
    pub groups: Vec<Group>,
}

/// Copies of one body to place.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub desc: CreatureDesc,
    pub count: u32,
    pub placement: Placement,
    /// Groups with the same key share a creature type.
    pub type_key: String,
}

impl LoadedScenario {
    /// Reads a scenario file and every creature file it names, and checks them all. Nothing is
    /// written.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::base::input::read_text(path, "read the scenario file")?;
        Self::from_ron(&text, path)
    }

    /// As [`LoadedScenario::load`], from the scenario's text; `path` names it in errors and is
    /// where creature paths are resolved from.
    pub fn from_ron(text: &str, path: &Path) -> Result<Self> {
        let scenario = Scenario::parse(text, path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let mut groups = Vec::with_capacity(scenario.population.len());
        let mut world = WorldSize::default();
        // The original lets a creature's mouth sit on its heart; the paper does not.
        let shared_organs = scenario.preset == crate::io::scenario::Preset::Original;
        let default_count = match scenario.evolution.map(|e| e.rule) {
            Some(Rule::Contest) => 50,
            _ => 1,
        };
        for (k, entry) in scenario.population.iter().enumerate() {
            let where_ = find_string(text, &entry.creature);
            let count = entry.count.unwrap_or(default_count);
            if count == 0 {
                return Err(Error::input(
                    path,
                    where_,
                    format!("population[{k}].count is 0: give at least 1 or remove the entry"),
                ));
            }
            if count > 1 && !matches!(entry.placement, Placement::Random { .. }) {
                return Err(Error::input(
                    path,
                    where_,
                    format!(
                        "population[{k}] places {} copies at one spot: `At` and `AsAuthored` are for count 1; use `Random` for more",
                        count
                    ),
                ));
            }
            if let Placement::At {
                x,
                y,
                angle_degrees,
            } = entry.placement
                && !(x.is_finite() && y.is_finite() && angle_degrees.is_finite())
            {
                return Err(Error::input(
                    path,
                    where_,
                    format!(
                        "population[{k}].placement: coordinates and angle must be finite numbers"
                    ),
                ));
            }
            // `…/types.csv#N` (type N of a run; `types.ron#N` too, as earlier versions named
            // it) or `…/step_….json#N` (of a checkpoint).
            let typed = entry.creature.rsplit_once('#').filter(|(types_path, _)| {
                types_path.ends_with(crate::io::history::TYPES_CSV)
                    || types_path.ends_with(crate::io::history::TYPES_RON)
                    || types_path.ends_with(".json")
            });
            let (desc, file) = if let Some((types_path, index)) = typed {
                let file = base.join(types_path);
                let index: u32 = index.parse().map_err(|_| {
                    Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: `{index}` after `#` is not a type number"
                        ),
                    )
                })?;
                let checkpoint = types_path.ends_with(".json");
                let run = file.parent().unwrap_or(Path::new("."));
                // A file that is not there is the scenario's error, at the entry that names
                // it (as a missing creature file is); one that is there but bad is its own.
                let there = if checkpoint {
                    file.is_file()
                } else {
                    crate::io::history::has_types(run)
                };
                if !there {
                    return Err(Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: no {} {} (paths are relative to the scenario's folder)",
                            if checkpoint {
                                "checkpoint at"
                            } else {
                                "types.csv (nor an earlier version's types.ron) in"
                            },
                            if checkpoint { &file } else { run }.display()
                        ),
                    ));
                }
                let types = if checkpoint {
                    crate::io::checkpoint::Checkpoint::load(&file)?.types
                } else {
                    crate::io::history::load_types(run)?
                };
                let Some(info) = types.get(&index) else {
                    return Err(Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: {} has no type {index}",
                            file.display()
                        ),
                    ));
                };
                let Some(mut desc) = info.description.clone() else {
                    return Err(Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: the run did not keep the body of type {index} (its peak was {}; a run keeps the bodies of types that reached `bodies_from_peak` creatures, and of those alive at its end): rerun it with `--all-bodies`, or name a type it kept",
                            info.peak
                        ),
                    ));
                };
                desc.name = info.name.clone();
                desc.validate_allowing_mouth_on_heart().map_err(|m| {
                    Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: type {index} of {}: {m}",
                            file.display()
                        ),
                    )
                })?;
                (desc, file)
            } else {
                let file = base.join(&entry.creature);
                if !file.is_file() {
                    return Err(Error::input(
                        path,
                        where_,
                        format!(
                            "population[{k}].creature: no creature file at {} (paths are relative to the scenario's folder)",
                            file.display()
                        ),
                    ));
                }
                let text = crate::base::input::read_text(&file, "read the creature file")?;
                if OriginalFile::recognise(&text) {
                    if entry.count.is_some() || entry.placement != Placement::default() {
                        return Err(Error::input(
                            path,
                            where_,
                            format!(
                                "population[{k}] names an original creature file: its creatures go where they were, so leave out `count` and `placement`"
                            ),
                        ));
                    }
                    let rule = if shared_organs {
                        crate::io::original::MouthOnHeart::Keep
                    } else {
                        crate::io::original::MouthOnHeart::Refuse
                    };
                    let original = OriginalFile::parse_as(&text, &file, rule)?;
                    for (c, body) in original.bodies() {
                        check_fits(&body, &scenario.world)
                            .map_err(|m| Error::input(&file, Some((c.line, 1)), m))?;
                        world.add(1, &body).map_err(|m| {
                            Error::input(path, where_, format!("population[{k}]: {m}"))
                        })?;
                        groups.push(Group {
                            type_key: format!("{}#s{}", entry.creature, c.species),
                            desc: body,
                            count: 1,
                            placement: Placement::AsAuthored,
                        });
                    }
                    continue;
                }
                (
                    CreatureDesc::from_ron_with(&text, &file, shared_organs)?,
                    file,
                )
            };
            if desc.mouth_on_heart() && !shared_organs {
                return Err(Error::input(
                    path,
                    where_,
                    format!(
                        "population[{k}].creature: {} has its mouth on its heart (point {}); the paper keeps them on different points: give the scenario `preset: Original` to take it as the original does",
                        file.display(),
                        desc.heart
                    ),
                ));
            }
            check_fits(&desc, &scenario.world).map_err(|m| Error::input(&file, None, m))?;
            world
                .add(u64::from(count), &desc)
                .map_err(|m| Error::input(path, where_, format!("population[{k}]: {m}")))?;
            groups.push(Group {
                type_key: entry.species.clone().unwrap_or_else(|| format!("#{k}")),
                desc,
                count,
                placement: entry.placement,
            });
        }
        let physics = &scenario.physics;
        if physics.integrator == crate::base::physics::Integrator::ModifiedEuler
            && physics.auto_substeps
            && physics.base_damping == 0.0
            && groups.iter().all(|g| {
                g.desc
                    .segments
                    .iter()
                    .all(|s| s.damping.unwrap_or(physics.damping) == 0.0)
            })
        {
            return Err(Error::input(
                path,
                None,
                "physics: `auto_substeps: true` cannot make `integrator: ModifiedEuler` stable here: nothing in this scene damps a vibration (base_damping and every segment's damping are 0), and modified Euler gains a factor √(1 + (h·ω)²/2) of amplitude per substep on an undamped vibration at any h; use `auto_substeps: true` with SemiImplicitEuler, VelocityVerlet, SplitExactDamping or RungeKutta4",
            ));
        }
        Ok(LoadedScenario {
            path: path.to_path_buf(),
            scenario,
            groups,
        })
    }

    /// Total creatures the population asks for.
    pub fn requested_population(&self) -> u64 {
        self.groups.iter().map(|g| g.count as u64).sum()
    }

    /// Distinct creature types the population founds.
    pub fn founding_types(&self) -> usize {
        let mut keys: Vec<&str> = self.groups.iter().map(|g| g.type_key.as_str()).collect();
        keys.sort_unstable();
        keys.dedup();
        keys.len()
    }
}

/// The 1-based line and column of the first quoted occurrence of `needle` in `text`.
fn find_string(text: &str, needle: &str) -> Option<(usize, usize)> {
    let quoted = format!("\"{needle}\"");
    let at = text.find(&quoted)?;
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(at, |nl| at - nl - 1) + 1;
    Some((line, col))
}
