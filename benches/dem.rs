//! Benchmark placeholder for the dem module; prints a table when built out.

fn main() {
    println!("dem: no benchmarks yet");
}
