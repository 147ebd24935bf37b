use bus::scenario::Scenario;
const BASE: &str = "name = \"bad\"\nduration = 5.0\n\n[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n";
#[test]
fn explore() {
    let text = std::fs::read_to_string("/tmp/qx/cases.txt").unwrap();
    for case in text.split("\n====\n") {
        let full = case.replace("{BASE}", BASE);
        match Scenario::parse(&full, "bad.toml") {
            Ok(_) => println!("OK   <<{}>>", case.replace('\n', "\\n")),
            Err(e) => println!("ERR  <<{}>>\n     field={:?}\n     {}", case.replace('\n', "\\n"), e.field, e),
        }
    }
}
