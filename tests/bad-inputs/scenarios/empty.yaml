# expect 2: armplan: error: {file}: the file is empty
