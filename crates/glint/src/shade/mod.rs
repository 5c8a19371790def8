//! The illumination equation.
