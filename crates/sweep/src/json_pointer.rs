//! JSON Pointer (RFC 6901) assignment: the override of one sweep case.

use serde_json::Value;

/// Sets the value at `pointer` (e.g. `/final/V`, `/model/states/1/upper`) in `target`. The
/// parent must exist; an object's last key may be new, an array's index must exist.
pub fn set_pointer(target: &mut Value, pointer: &str, value: Value) -> Result<(), String> {
    if pointer.is_empty() || !pointer.starts_with('/') {
        return Err(format!(
            "'{pointer}' is not a JSON Pointer; write it as /key/key/... (e.g. /final/V)"
        ));
    }
    let tokens: Vec<String> = pointer[1..]
        .split('/')
        .map(|t| t.replace("~1", "/").replace("~0", "~"))
        .collect();
    let (last, parents) = tokens.split_last().expect("a pointer has a token");
    let mut here = target;
    let mut walked = String::new();
    for token in parents {
        walked.push('/');
        walked.push_str(token);
        here = match here {
            Value::Object(map) => map.get_mut(token),
            Value::Array(items) => token.parse::<usize>().ok().and_then(|i| items.get_mut(i)),
            _ => None,
        }
        .ok_or_else(|| format!("the base problem has nothing at {walked}; check the pointer"))?;
    }
    match here {
        Value::Object(map) => {
            map.insert(last.clone(), value);
            Ok(())
        }
        Value::Array(items) => {
            let n = items.len();
            let slot = last
                .parse::<usize>()
                .ok()
                .and_then(|i| items.get_mut(i))
                .ok_or_else(|| {
                    format!("{pointer}: '{last}' is not an index of this array of {n} items")
                })?;
            *slot = value;
            Ok(())
        }
        _ => Err(format!(
            "{pointer}: {walked} is a number, string or boolean, not an object or array"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn sets_replaces_and_refuses() {
        let mut v = json!({"final": {"V": 1}, "model": {"states": [{"upper": 1}, {"upper": 2}]}, "a/b": {"~": 0}});
        set_pointer(&mut v, "/final/V", json!(25000)).unwrap();
        set_pointer(&mut v, "/final/h", json!(2)).unwrap();
        set_pointer(&mut v, "/model/states/1/upper", json!(3)).unwrap();
        set_pointer(&mut v, "/a~1b/~0", json!(4)).unwrap();
        assert_eq!(
            v,
            json!({"final": {"V": 25000, "h": 2}, "model": {"states": [{"upper": 1}, {"upper": 3}]}, "a/b": {"~": 4}})
        );
        assert!(set_pointer(&mut v, "/model/nothing/x", json!(1))
            .unwrap_err()
            .contains("/model/nothing"));
        assert!(set_pointer(&mut v, "/model/states/7", json!(1)).is_err());
        assert!(set_pointer(&mut v, "/final/V/x", json!(1)).is_err());
        assert!(set_pointer(&mut v, "final/V", json!(1)).is_err());
    }
}
