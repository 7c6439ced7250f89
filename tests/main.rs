mod it {
    pub mod render;
}
