# bad model: the top level is a plain scalar
just some text
