# expect 2: armplan: error: {file}: field '(top level)': expected a map, got a list
- just
- a list
