# inputs as a list
degrees: true
inputs: [1, 2]
