//! The one integration-test binary: one module per area (the lead adds more).

mod it {
    pub mod fit;
    pub mod io;
}
