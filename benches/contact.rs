//! Benchmark placeholder for the contact module; prints a table when built out.

fn main() {
    println!("contact: no benchmarks yet");
}
