//! The physics of a step (stages 1–3): oscillation, friction accumulation, integration, run body by
//! body by the body pass; the integrators and the stability guard.

pub mod body_pass;
pub mod friction;
pub mod integration;
pub mod integrators;
pub mod numerics;
pub mod oscillation;
pub mod plugin;
pub mod stability;
pub mod stages;
pub mod torsion;
