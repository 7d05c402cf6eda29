#pragma once
// Placeholder: filled in by the work on issues #4/#5.
