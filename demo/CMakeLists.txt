# demo programs
