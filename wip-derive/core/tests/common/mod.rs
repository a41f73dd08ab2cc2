//! What the engine's integration tests share.

/// Every `#[model(...)]` struct of `models/src`, in file order: what the derive sees.
pub fn models() -> Vec<syn::DeriveInput> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/src");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("models/src exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    paths.sort();
    let mut out = Vec::new();
    for path in paths {
        let source = std::fs::read_to_string(&path).expect("readable model source");
        // A URDF path is relative to the models crate, not to this one.
        let source = source
            .replace("urdf = \"", &format!("urdf = \"{dir}/../"))
            .replace("include = \"", &format!("include = \"{dir}/../"));
        let file = syn::parse_file(&source).expect("model source parses");
        for item in file.items {
            if let syn::Item::Struct(s) = item {
                if s.attrs.iter().any(|a| a.path().is_ident("model")) {
                    out.push(syn::parse2(quote::ToTokens::to_token_stream(&s)).expect("struct"));
                }
            }
        }
    }
    out
}
