# examples are added here
