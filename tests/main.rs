mod it {
    pub mod render;
    pub mod report;
}
