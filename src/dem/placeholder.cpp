// Placeholder until the module lands; its owner replaces this file.
namespace fluidize::dem {}
