# Thin main() code only: everything testable lives in lib/.
