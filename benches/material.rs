//! Benchmark placeholder for the material module; prints a table when built out.

fn main() {
    println!("material: no benchmarks yet");
}
