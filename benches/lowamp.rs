//! Benchmark placeholder for the lowamp module; prints a table when built out.

fn main() {
    println!("lowamp: no benchmarks yet");
}
