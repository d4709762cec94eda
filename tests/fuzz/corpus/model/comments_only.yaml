# bad model: nothing but comments
# name: base
