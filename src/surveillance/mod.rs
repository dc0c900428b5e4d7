//! Sensor footprints, the separation angle β, feasible regions and ring sizing (paper §3).
