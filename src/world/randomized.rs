//! A world file with distributions ([`super::distribution`]): the space of
//! worlds it describes, each one a concrete world validated like a file.

use std::sync::Arc;

use toml_edit::{DocumentMut, Value};

use super::distribution::{self, sampled_value, Parameter, Sampled, ShapeError};
use super::{validate, World, WorldError};

/// The worlds a file with distributions describes.
#[derive(Debug)]
pub struct Space {
    /// The file (after any `--set`), distributions and all.
    doc: DocumentMut,
    /// The file's text, for line numbers.
    text: String,
    /// The file's name in messages.
    pub file: String,
    /// Its distributed fields, in document order.
    pub parameters: Vec<Parameter>,
}

impl Space {
    /// The space `text` describes, or `None` when it has no distribution
    /// (or does not parse: [`World::parse`] reports that).
    pub(super) fn of(text: &str, file: &str) -> Result<Option<Space>, WorldError> {
        let Ok(doc) = text.parse::<DocumentMut>() else {
            return Ok(None);
        };
        let parameters = distribution::find(&doc).map_err(|e| shape_error(text, file, e))?;
        if parameters.is_empty() {
            return Ok(None);
        }
        if let Some(p) = parameters.iter().find(|p| p.field == "sim.seed") {
            return Err(shape_error(
                text,
                file,
                ShapeError {
                    field: p.field.clone(),
                    written: p.written.clone(),
                    reason: "the seed draws the distributions and cannot be one".into(),
                },
            ));
        }
        Ok(Some(Space {
            doc,
            text: text.to_string(),
            file: file.to_string(),
            parameters,
        }))
    }

    /// Every parameter's nominal quantile.
    pub fn nominal(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.nominal).collect()
    }

    /// The quantiles `seed` draws, one per parameter.
    pub fn draw(&self, seed: u64) -> Vec<f64> {
        self.parameters
            .iter()
            .map(|p| distribution::draw(seed, &p.field))
            .collect()
    }

    /// The fields' values at quantiles `u`.
    pub fn values(&self, u: &[f64]) -> Vec<Sampled> {
        self.parameters
            .iter()
            .zip(u)
            .map(|(p, &u)| Sampled {
                field: p.field.clone(),
                value: sampled_value(&p.distribution.quantile(u)),
                quantile: u,
            })
            .collect()
    }

    /// The concrete world text at quantiles `u`: every distribution
    /// replaced by its value, every other byte kept.
    pub fn text_at(&self, u: &[f64]) -> String {
        let values: Vec<Value> = self
            .parameters
            .iter()
            .zip(u)
            .map(|(p, &u)| p.distribution.quantile(u))
            .collect();
        distribution::substitute(&self.doc, &self.parameters, &values)
    }

    /// The world at quantiles `u`, validated; `how` says how it was drawn
    /// in errors (`seed 7`).
    pub fn world_at(self: &Arc<Self>, u: &[f64], how: &str) -> Result<World, WorldError> {
        let label = format!("{} ({how})", self.file);
        let mut world = World::parse_concrete(&self.text_at(u), &label)?;
        world.file = self.file.clone();
        world.sampled = self.values(u);
        world.space = Some(Arc::clone(self));
        Ok(world)
    }

    /// The world `seed` draws.
    pub fn world_of_seed(self: &Arc<Self>, seed: u64) -> Result<World, WorldError> {
        self.world_at(&self.draw(seed), &format!("seed {seed}"))
    }

    /// Refuses a distribution whose support leaves its field's valid range:
    /// each end of each support, with every other field nominal, must give
    /// a valid world.
    pub(super) fn check_support(&self) -> Result<(), WorldError> {
        let nominal: Vec<Value> = self
            .parameters
            .iter()
            .map(|p| p.distribution.quantile(p.nominal))
            .collect();
        for (k, p) in self.parameters.iter().enumerate() {
            for end in p.distribution.extremes() {
                let mut values = nominal.clone();
                values[k] = end.clone();
                let text = distribution::substitute(&self.doc, &self.parameters, &values);
                if let Err(e) = World::parse_concrete(&text, &self.file) {
                    return Err(self.support_error(p, &end, e));
                }
            }
        }
        Ok(())
    }

    fn support_error(&self, p: &Parameter, end: &Value, e: WorldError) -> WorldError {
        let end = sampled_value(end);
        let why = match e {
            WorldError::Invalid { field, reason, .. } if field == p.field => {
                format!("but the field {reason}")
            }
            WorldError::Invalid {
                field,
                value,
                reason,
                ..
            } => format!("where {field} = {value}: {reason}"),
            WorldError::Syntax { message, .. } => {
                format!("where the world does not parse: {message}")
            }
            other => format!("where {other}"),
        };
        shape_error(
            &self.text,
            &self.file,
            ShapeError {
                field: p.field.clone(),
                written: p.written.clone(),
                reason: format!("its support reaches {end}, {why}"),
            },
        )
    }
}

fn shape_error(text: &str, file: &str, e: ShapeError) -> WorldError {
    WorldError::Invalid {
        file: file.to_string(),
        line: validate::line_of(text, &e.field),
        field: e.field,
        value: e.written,
        reason: e.reason,
    }
}
