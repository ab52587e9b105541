//! The C ABI (see include/wallimpact.h).
