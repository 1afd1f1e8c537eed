//! The FrictionWedge FMI 3.0 FMU binary: FMI 3.0 Co-Simulation exports of the friction-wedge
//! model.

fmi3_slave::export_fmi3!(friction_wedge::fmu::FrictionWedge);
