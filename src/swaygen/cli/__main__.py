from swaygen.cli import main

main()
