# expect 2: armplan: error: {file}: malformed YAML at line 3, column 1: end of sequence flow not found
name: [unclosed
