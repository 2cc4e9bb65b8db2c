//! Mutation of creature descriptions (being written).
