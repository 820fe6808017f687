//! Chi-square tests of every BSDF and light sampler against its pdf
//! (being written).
