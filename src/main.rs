//! The `relay` command-line tool.

fn main() {
    println!("relay");
}
