//! Benchmark placeholder for the signal module; prints a table when built out.

fn main() {
    println!("signal: no benchmarks yet");
}
